"""Wonham's Small Factory with the kernel API, reproducing TCT's log.

Two machines feed each other through a one-slot buffer; the buffer must not
overflow or underflow, and a broken MACH2 is repaired before MACH1.

    python examples/small_factory.py [OUT_DIR]

prints ``FACT (9,24)``, ``SPEC (4,22)``, ``SUPER (12,24)`` and the control
data, and with ``OUT_DIR`` writes every automaton there as TCT ADS (with its
state map) and SUPER as DOT.
"""

from __future__ import annotations

import sys
from pathlib import Path

import lookahead_dsl as la


def create(name: str, size: int, transitions, marked) -> la.Automaton:
    """Like TCT's ``create``: the events are the labels used, odd = controllable."""
    labels = sorted({label for _, label, _ in transitions})
    return la.Automaton.build(name, [la.Event.tct(l) for l in labels], size, transitions, marked=marked)


def main(argv: list[str]) -> int:
    mach1 = create("MACH1", 3, [(0, 11, 1), (1, 10, 0), (1, 12, 2), (2, 13, 0)], [0])
    mach2 = create("MACH2", 3, [(0, 21, 1), (1, 20, 0), (1, 22, 2), (2, 23, 0)], [0])
    fact = la.sync(mach1, mach2, name="FACT")
    # buffer: MACH1 finishing (10) fills it, MACH2 starting (21) empties it
    buf = la.selfloop(create("BUF", 2, [(0, 10, 1), (1, 21, 0)], [0]), [11, 12, 13, 20, 22, 23], name="BUFSPEC")
    # breakdown: while MACH2 is down (22 .. 23), MACH1 is not repaired (13)
    br = la.selfloop(create("BR", 2, [(0, 22, 1), (1, 23, 0), (0, 13, 0)], [0]), [10, 11, 12, 20, 21], name="BRSPEC")
    spec = la.meet(buf, br, name="SPEC")
    sup = la.supcon(fact, spec, name="SUPER")
    for g in (fact, spec, sup):
        print(f"{g.name} ({g.num_states},{g.num_transitions})")
    print(f"SUPER controllable: {la.is_controllable(fact, sup)}, nonblocking: {la.is_nonblocking(sup)}")
    for state, events in la.condat(fact, sup).items():
        print(f"  disable at {state}: {' '.join(map(str, events))}")
    if argv:
        out = Path(argv[0])
        out.mkdir(parents=True, exist_ok=True)
        for g in (mach1, mach2, buf, br, fact, spec, sup):
            la.write_ads(g, out / f"{g.name}.ADS")
        la.write_dot(sup, out / "SUPER.dot")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
