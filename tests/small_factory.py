"""Wonham's Small Factory (TCT's tutorial example), built with the kernel."""

from lookahead_dsl.automata import Automaton, Event, meet, selfloop, supcon, sync


def tct_automaton(name: str, size: int, transitions, marked) -> Automaton:
    """Like TCT ``create``: the alphabet is the labels used, parity decides."""
    labels = sorted({label for _, label, _ in transitions})
    return Automaton.build(name, [Event.tct(l) for l in labels], size, transitions, marked=marked)


def machine(name: str, k: int) -> Automaton:
    """MACHk: idle -k1-> working -k0-> idle, working -k2-> down -k3-> idle."""
    t = [(0, 10 * k + 1, 1), (1, 10 * k, 0), (1, 10 * k + 2, 2), (2, 10 * k + 3, 0)]
    return tct_automaton(name, 3, t, [0])


def small_factory() -> dict[str, Automaton]:
    mach1, mach2 = machine("MACH1", 1), machine("MACH2", 2)
    buf = tct_automaton("BUF", 2, [(0, 10, 1), (1, 21, 0)], [0])
    buf = selfloop(buf, [11, 12, 13, 20, 22, 23], name="BUFSPEC")
    br = tct_automaton("BR", 2, [(0, 22, 1), (1, 23, 0), (0, 13, 0)], [0])
    br = selfloop(br, [10, 11, 12, 20, 21], name="BRSPEC")
    fact = sync(mach1, mach2, name="FACT")
    spec = meet(buf, br, name="SPEC")
    return {
        "MACH1": mach1,
        "MACH2": mach2,
        "BUFSPEC": buf,
        "BRSPEC": br,
        "FACT": fact,
        "SPEC": spec,
        "SUPER": supcon(fact, spec, name="SUPER"),
    }
