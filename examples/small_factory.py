"""Wonham's Small Factory through the Python API: FACT, SPEC and SUPER.

    python examples/small_factory.py

Two machines (start 1, finish 0, break 2, repair 3) feed a one-slot buffer;
the spec keeps the buffer from over- or underflowing and has machine 2
repaired first.  Prints each automaton's size and checks the supervisor.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import lookahead_dsl as la  # noqa: E402
from lookahead_dsl import Automaton, Event  # noqa: E402


def tct(name, size, transitions, marked=(0,)):
    """An automaton TCT-style: the alphabet is the labels used, odd = controllable."""
    labels = sorted({label for _, label, _ in transitions})
    return Automaton.build(name, [Event.tct(l) for l in labels], size, transitions, marked=marked)


def machine(k):
    idle, working, down = 0, 1, 2
    return tct(f"MACH{k}", 3, [(idle, 10 * k + 1, working), (working, 10 * k, idle),
                               (working, 10 * k + 2, down), (down, 10 * k + 3, idle)])


def main():
    mach1, mach2 = machine(1), machine(2)
    buf = la.selfloop(tct("BUF", 2, [(0, 10, 1), (1, 21, 0)]), [11, 12, 13, 20, 22, 23], name="BUFSPEC")
    br = la.selfloop(tct("BR", 2, [(0, 22, 1), (1, 23, 0), (0, 13, 0)]), [10, 11, 12, 20, 21], name="BRSPEC")
    fact = la.sync(mach1, mach2, name="FACT")
    spec = la.meet(buf, br, name="SPEC")
    sup = la.supcon(fact, spec, name="SUPER")
    for g in (mach1, mach2, buf, br, fact, spec, sup):
        print(f"{g.name:<8} {g.num_states:>3} states {g.num_transitions:>3} transitions")
    print(f"SUPER controllable: {la.is_controllable(fact, sup)}, nonblocking: {la.is_nonblocking(sup)}")
    print("control data (state: disabled events):",
          ", ".join(f"{s}: {evs}" for s, evs in sorted(la.condat(fact, sup).items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
