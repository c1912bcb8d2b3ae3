"""Why two synthesis engines: SUP(q) with the online one and with the kernel's ``supcon``.

The online supervisor synthesizes SUP(q) on its own representation
(``online.synthesis.supervise`` on a ``Product``: tuples of window states, the
clashes already cut away); the kernel's ``supcon`` (automata/synthesis.py)
works on two ``Automaton`` objects, plant and spec.  On the same products, in
one run, this times

- online: ``supervise(p)``;
- kernel: the product as a plant automaton (with one uncontrollable edge to a
  sink for each state whose uncontrollable event leaves K(q)) and K(q) as the
  spec, then ``supcon(plant, spec)``; the conversion and ``supcon`` are timed
  apart, and the conversion is the least the kernel route needs;

and checks that both give the same |SUP(q)| and the same controllable events
at q.  Products: every group product of the paper's run (window reading,
N = 3: by group, and as one product of all windows), and the products of a
6-robot fleet on 15 x 20 (horizon reading, one group, N = 2, 3 and 4).  Prints medians per product and the kernel/online ratios.
Run from the repository root: ``python benchmarks/synthesis.py [--repeat R]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from online import fleet_model  # noqa: E402

from lookahead_dsl import api  # noqa: E402
from lookahead_dsl.automata import Automaton, Event, supcon  # noqa: E402
from lookahead_dsl.online import OnlineSupervisor, run_supervisor  # noqa: E402
from lookahead_dsl.online.conflicts import conflict_groups  # noqa: E402
from lookahead_dsl.online.product import Product, horizon_product, window_product  # noqa: E402
from lookahead_dsl.online.synthesis import supervise  # noqa: E402
from lookahead_dsl.warehouse.robots import robot_models  # noqa: E402


def group_products(sup: OnlineSupervisor, states) -> list[Product]:
    """The products the supervisor would synthesize at ``states`` (its groups, its reading)."""
    s = sup.settings
    out = []
    for state in states:
        windows = sup.windows(state)
        split = s.reading == "window" and s.factor
        groups = conflict_groups(windows, sup.mutex) if split else [sup.robot_ids]
        pos = {r: k for k, r in enumerate(sup.robot_ids)}
        for g in groups:
            ws = [windows[pos[r]] for r in g]
            if s.reading == "window":
                out.append(window_product(ws, sup.mutex, s.attitude, sup.uncontrollable, sup.obstacles))
            else:
                out.append(horizon_product(ws, sup.mutex, s.attitude, s.n, sup.uncontrollable, sup.obstacles))
    return out


def as_automata(p: Product, unc: frozenset[int]) -> tuple[Automaton, Automaton, int]:
    """(plant, spec K(q), the label of the edge out of K(q)) for the kernel."""
    labels = sorted({lab for row in p.succ for lab, _ in row} | unc)
    out_label = 2 * (max(labels, default=0) // 2 + 1)  # even: uncontrollable in TCT's parity
    events = [Event(lab, lab not in unc) for lab in labels] + [Event(out_label, False)]
    triples = [(u, lab, v) for u, row in enumerate(p.succ) for lab, v in row]
    sink = p.size
    plant = Automaton.build(
        "G",
        events,
        p.size + 1,
        triples + [(u, out_label, sink) for u in sorted(p.bad)],
        marked=[i for i in range(p.size) if p.marked[i]],
    )
    spec = Automaton.build("K", events, p.size, triples, marked=range(p.size))
    return plant, spec, out_label


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def compare(label: str, products: list[Product], unc: frozenset[int], repeat: int) -> None:
    online_t, convert_t, kernel_t = [], [], []
    for p in products:
        ours = kern = conv = None
        for _ in range(repeat):
            group, t = timed(supervise, p, unc)
            ours = t if ours is None else min(ours, t)
            (plant, spec, out_label), t = timed(as_automata, p, unc)
            conv = t if conv is None else min(conv, t)
            sup, t = timed(supcon, plant, spec)
            kern = t if kern is None else min(kern, t)
        controllable = tuple(sorted(lab for lab in group.enabled if lab not in unc))
        theirs = () if sup.is_empty() else tuple(sorted(sup.delta[sup.initial or 0]))
        assert (group.size, controllable) == (sup.num_states, theirs), (label, group.size, sup.num_states)
        online_t.append(ours)
        convert_t.append(conv)
        kernel_t.append(kern)
    sizes = [p.size for p in products]
    med = statistics.median
    print(
        f"== {label}: {len(products)} products, {min(sizes)}..{max(sizes)} states (median {med(sizes):.0f});"
        " |SUP(q)| and gamma(q) agree on all"
    )
    print(f"   online supervise          median {med(online_t) * 1e6:9.1f} us")
    print(f"   kernel supcon alone       median {med(kernel_t) * 1e6:9.1f} us   x{med(kernel_t) / med(online_t):6.1f}")
    print(
        f"   kernel conversion+supcon  median {med([a + b for a, b in zip(convert_t, kernel_t)]) * 1e6:9.1f} us"
        f"   x{med([a + b for a, b in zip(convert_t, kernel_t)]) / med(online_t):6.1f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="timings per product (the fastest is kept)")
    args = ap.parse_args()
    print("(times: the fastest of --repeat runs per product, medians over products; the machine may be shared)")
    model = api.load(str(ROOT / "specs" / "paper_case_study.des"))
    sup = OnlineSupervisor(model)
    run = run_supervisor(OnlineSupervisor(model))
    states = [sup.state_at(step.state) for step in run.steps]
    compare("paper case study, window, N = 3, by group", group_products(sup, states), sup.uncontrollable, args.repeat)
    whole = OnlineSupervisor(model, factor=False)
    compare(
        "paper case study, window, N = 3, one product", group_products(whole, states), sup.uncontrollable, args.repeat
    )
    fleet = fleet_model(6, seed=1)
    rms = robot_models(fleet)
    for n in (2, 3, 4):
        big = OnlineSupervisor(fleet, rms, n=n, reading="horizon", guard="rescue", choice="progress")
        walk = run_supervisor(
            OnlineSupervisor(fleet, rms, n=n, reading="horizon", guard="rescue", choice="progress"), steps=60
        )
        states = [big.state_at(step.state) for step in walk.steps[::3]]
        compare(f"6 robots on 15 x 20, horizon, N = {n}", group_products(big, states), big.uncontrollable, args.repeat)


if __name__ == "__main__":
    main()
