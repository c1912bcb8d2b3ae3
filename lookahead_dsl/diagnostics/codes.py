"""The one catalogue of diagnostic codes: code -> (short title, family).

Every stage that reports a coded diagnostic takes its code from here;
:class:`~lookahead_dsl.diagnostics.Diagnostic` refuses a code that is not in
the catalogue, and tests/test_codes.py checks that each family's codes are
raised by its own stages only and that every code is raised somewhere.

- ``language`` (syntax/ and semantics/): E0xx syntax, E1xx files, names and
  settings, E2xx robots, E3xx the grid, E4xx lookahead, E5xx changes during a
  run, E6xx automata, E7xx compositions, W0xx warnings (they do not fail
  ``check``); each has a golden case in ``tests/cases/check/``;
- ``warehouse`` (the robot models and the plant): E45x, W40x;
- ``firmware`` (codegen/): E80x, W80x;
- ``host`` (host/ and ``lookahead serve``): E85x;
- ``files`` (formats/, export/, importers/ and the command line's readers
  and writers): E90x TCT ADS, E919 the command line's event lists, E92x
  libFAUDES ``.gen``, E93x control data, E94x MovingAI maps and scenarios;
  W9xx.
"""

from __future__ import annotations

from typing import Literal

Family = Literal["language", "warehouse", "firmware", "host", "files"]

# The stages (top-level modules of the package) that report each family.
STAGES: dict[Family, frozenset[str]] = {
    "language": frozenset({"syntax", "semantics"}),
    "warehouse": frozenset({"warehouse"}),
    "firmware": frozenset({"codegen"}),
    "host": frozenset({"host", "cli"}),
    "files": frozenset({"formats", "export", "cli", "importers"}),
}

LANGUAGE: dict[str, str] = {
    # syntax (stop at the first)
    "E001": "unexpected token",
    "E002": "unexpected character",
    "E003": "unexpected end of file",
    "E004": "unclosed string",
    "E005": "unknown word",
    "E006": "number too long",
    "E007": "too many tokens",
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
    "E115": "includes nested too deep",
    "E116": "list too large",
    "E117": "automaton file cannot be loaded",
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
    "E309": "robot path searches over the limit",
    "E310": "cell in lanes of opposite directions",
    # lookahead
    "E401": "lookahead below 1",
    "E402": "conflicting lookahead options",
    "E403": "unknown choice policy",
    "E404": "unknown blocking guard",
    "E405": "grown lookahead not above the lookahead",
    "E406": "admit below 1",
    "E407": "admit with guard plan",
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
    "W009": "zone capacity binds no robot",
}
WAREHOUSE: dict[str, str] = {
    "E451": "no warehouse to build robot models for",
    "E452": "no path for a task",
    "W401": "plant or supervisor over the state budget",
}
FIRMWARE: dict[str, str] = {
    "E801": "no warehouse robots to generate firmware for",
    "E802": "unknown transport",
    "E803": "port out of range",
    "E804": "unknown port or line colour",
    "E805": "calibration value must be positive",
    "E806": "two devices share a port",
    "E807": "robot without a task",
    "E808": "unknown parking or delivery side",
    "E809": "not a Bluetooth address",
    "W801": "host address the brick cannot reach",
}
HOST: dict[str, str] = {
    "E851": "run log of another spec",
    "E852": "no warehouse robots to serve",
    "E853": "no run log to resume",
    "E854": "damaged run log",
    "E855": "run log of another format",
    "E856": "run log could not be written",
}
FILES: dict[str, str] = {
    "E901": "cannot read or write a file",
    "E902": "bad state size",
    "E903": "state out of range",
    "E904": "malformed line",
    "E905": "nondeterministic transition",
    "E906": "event label out of range",
    "E907": "text before the first section",
    "E908": "too many events for TCT",
    "E910": "product over the budget",
    "E911": "trace is not JSON",
    "E912": "trace nested too deep",
    "E913": "bad trace field",
    "E914": "trace of another spec",
    "E919": "unknown event in an event list",
    "E921": "malformed .gen file",
    "E922": "unknown or repeated state or event in a .gen file",
    "E923": "nondeterministic .gen file",
    "E924": "two .gen events with one number",
    "E925": "too many states in a .gen file",
    "E931": "malformed control data",
    "E932": "control data of another supervisor",
    # MovingAI maps and scenarios (importers/)
    "E940": "cannot read a MovingAI file",
    "E941": "bad map header",
    "E942": "bad map row",
    "E943": "bad scenario header",
    "E944": "bad scenario line",
    "E945": "scenario does not fit the map",
    "W901": "events renumbered for TCT",
    "W902": "supcon spec lacks plant events",
    "W903": "supcon input not trim",
}
FAMILIES: dict[Family, dict[str, str]] = {
    "language": LANGUAGE,
    "warehouse": WAREHOUSE,
    "firmware": FIRMWARE,
    "host": HOST,
    "files": FILES,
}
CODES: dict[str, str] = {code: title for family in FAMILIES.values() for code, title in family.items()}
FAMILY: dict[str, Family] = {code: name for name, family in FAMILIES.items() for code in family}


def title(code: str) -> str:
    """The short title of a code (``KeyError`` for a code not in the catalogue)."""
    return CODES[code]
