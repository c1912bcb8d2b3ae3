"""The one catalogue of language diagnostics: code -> short title.

Every code the parser or the checks emit is listed here, and every code here
has a golden case in ``tests/cases/check/`` (a test enforces both).
E0xx syntax, E1xx files, names and settings, E2xx robots, E3xx the grid,
E4xx lookahead, E5xx changes during a run, E6xx automata, E7xx compositions,
W... warnings (they do not fail ``check``).
"""

from __future__ import annotations

CODES: dict[str, str] = {
    # syntax (stop at the first)
    "E001": "unexpected token",
    "E002": "unexpected character",
    "E003": "unexpected end of file",
    "E004": "unclosed string",
    "E005": "unknown word",
    # files, names, constants, settings
    "E101": "cannot read file",
    "E102": "included file not found",
    "E103": "include cycle",
    "E104": "unknown constant",
    "E105": "duplicate name",
    "E106": "reserved word used as a name",
    "E107": "a list where a number is expected",
    "E108": "empty range",
    "E109": "block given twice",
    "E110": "setting given twice",
    "E111": "unknown setting",
    "E112": "bad setting value",
    "E113": "value out of range",
    "E114": "used before it is defined",
    # robots
    "E201": "unknown robot",
    "E202": "duplicate robot",
    "E203": "bad robot number",
    "E204": "incomplete task",
    "E205": "robot without a task",
    "E206": "task written two ways",
    "E207": "robots without a warehouse",
    "E208": "event number clash",
    "E209": "bad event scheme",
    # the grid
    "E301": "cell outside the grid",
    "E302": "item is not a storage cell",
    "E303": "unreachable cell",
    "E304": "robot placed on a rack or blocked cell",
    "E305": "missing or bad grid",
    "E306": "bad waiting area or delivery",
    "E307": "rack cannot be entered",
    "E308": "cell listed twice",
    # lookahead
    "E401": "lookahead below 1",
    "E402": "conflicting lookahead options",
    "E403": "unknown choice policy",
    "E404": "unknown blocking guard",
    "E405": "grown lookahead not above the lookahead",
    # changes during a run
    "E501": "arriving robot redefined",
    "E502": "robot not present at that step",
    "E503": "cannot block that cell",
    # automata
    "E601": "unknown state",
    "E602": "unknown event",
    "E603": "duplicate state",
    "E604": "duplicate event",
    "E605": "missing or repeated initial state",
    "E606": "nondeterministic transition",
    "E607": "event name clash",
    "E608": "controllability clash",
    "E609": "automaton without states",
    # compositions
    "E701": "unknown automaton",
    "E702": "unknown operation",
    "E703": "wrong arguments",
    # warnings
    "W001": "robots share a start",
    "W002": "robots share a goal",
    "W003": "automaton without marker states",
    "W004": "no mutual-exclusion rule",
    "W005": "controllability against TCT parity",
    "W006": "seed without random choice",
    "W007": "supcon spec lacks plant events",
    "W008": "supcon input not trim",
}


def title(code: str) -> str:
    """The short title of a code (``KeyError`` for a code not in the catalogue)."""
    return CODES[code]
