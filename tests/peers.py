"""Bridges from our automata to the reference tools (libFAUDES, TCT via pitct).

Test-only: the package itself never imports ``faudes`` or ``pitct``.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

from lookahead_dsl.automata import Automaton


@contextmanager
def stdout_silenced():
    """Point file descriptor 1 at /dev/null for the block: libFAUDES prints
    notes about optional graphics modules from C on import."""
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def faudes_event(label: int) -> str:
    return f"e{label}"


def to_faudes(faudes, g: Automaton):
    """A ``faudes.System`` with the same alphabet, states and transitions."""
    sys_ = faudes.System()
    for label in sorted(g.events):
        if g.events[label].controllable:
            sys_.InsControllableEvent(faudes_event(label))
        else:
            sys_.InsUncontrollableEvent(faudes_event(label))
    idx = [sys_.InsState() for _ in range(g.num_states)]
    ev = {label: sys_.EventIndex(faudes_event(label)) for label in g.events}
    if g.initial is not None:
        sys_.SetInitState(idx[g.initial])
    for m in sorted(g.marked):
        sys_.SetMarkedState(idx[m])
    for src, label, dst in g.transitions():
        sys_.SetTransition(idx[src], ev[label], idx[dst])
    return sys_


def faudes_events(faudes, labels):
    """A libFAUDES event set of our labels."""
    events = faudes.EventSet()
    for label in labels:
        events.Insert(faudes_event(label))
    return events


def faudes_supnorm(faudes, fe, fg, labels, null):
    """TCT's supnorm(E, G, null) evaluated with libFAUDES' operations on the
    generators ``fe``, ``fg`` (both over ``labels``):
    (L_m(E) ∩ L_m(G)) − P⁻¹P(L_m(G) − L_m(E)), trimmed."""
    sigma = faudes_events(faudes, labels)
    not_e = faudes.Generator()
    faudes.LanguageComplement(fe, sigma, not_e)
    unwanted = faudes.Generator()
    faudes.LanguageIntersection(fg, not_e, unwanted)
    seen = faudes.Generator()
    faudes.Project(unwanted, faudes_events(faudes, [l for l in labels if l not in set(null)]), seen)
    faudes.InvProject(seen, sigma)
    allowed = faudes.Generator()
    faudes.LanguageComplement(seen, sigma, allowed)
    both, result = faudes.Generator(), faudes.Generator()
    faudes.LanguageIntersection(fe, fg, both)
    faudes.LanguageIntersection(both, allowed, result)
    result.Trim()
    return result


def faudes_size(gen) -> tuple[int, int]:
    return gen.Size(), gen.TransRelSize()


class Tct:
    """TCT through pitct, in its own working directory."""

    def __init__(self, pitct, folder: Path):
        self.pitct = pitct
        self.folder = Path(folder)
        pitct.init(str(folder), overwrite=True)

    def create(self, name: str, g: Automaton) -> str:
        """Create ``name`` in TCT from ``g`` (state 0 must be initial)."""
        assert g.initial in (0, None)
        trans = list(g.transitions())
        self.pitct.create(name, g.num_states, trans, sorted(g.marked))
        return name

    def size(self, name: str) -> tuple[int, int]:
        return self.pitct.statenum(name), self.pitct.transnum(name)

    def automaton(self, name: str) -> Automaton:
        """A TCT DES read back through pitct (events by TCT's parity)."""
        from lookahead_dsl.automata import Event

        size = self.pitct.statenum(name)
        trans = [t[:3] for t in self.pitct.trans(name, convert=False)]
        labels = sorted({e for _, e, _ in trans})
        marked = self.pitct.marker(name, convert=False)
        return Automaton.build(name, [Event.tct(e) for e in labels], size, trans, marked=marked)

    def condat(self, plant: str, sup: str) -> dict[int, list[int]]:
        """TCT's control data, parsed from ``printdat``'s text (several
        ``state: events`` entries may share a line)."""
        self.pitct.condat(sup + "DAT", plant, sup)
        self.pitct.printdat(sup + "DAT_TXT", sup + "DAT", convert=False)
        text = (self.folder / (sup + "DAT_TXT.TXT")).read_text().split("control data:", 1)[1]
        if text.split() == ["empty."]:
            return {}
        data: dict[int, list[int]] = {}
        state = None
        for token in text.split():
            if token.endswith(":"):
                state = int(token[:-1])
                data[state] = []
            else:
                data[state].append(int(token))
        return {s: sorted(e) for s, e in sorted(data.items())}
