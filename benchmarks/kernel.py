"""Kernel benchmark: sync and supcon on the paper's 3-robot warehouse plant.

Builds three robot automata on a 7 x 10 grid (shortest paths, as in the
paper's eq. (1)-(3)), their synchronous product (about 21,000 states) and the
mutual-exclusion specification (the plant minus states where two robots share
a cell other than 0 and 71, all marked), then times, in the same run,

- ours: ``sync`` of the robots and ``supcon(plant, spec)``;
- libFAUDES: ``faudes.Parallel`` and ``faudes.SupCon`` on the same automata
  (converted before timing);
- TCT through ``pitct`` (``sync``, ``supcon``; file based), if installed.

Prints the medians of several repetitions (ours and libFAUDES run in turn in
each repetition, so load changes hit both alike), our/peer ratios, and
whether the sizes agree.  Run from the repository root:
``python benchmarks/kernel.py [--repeat N] [--tct-repeat M]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections import deque
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from lookahead_dsl.automata import Automaton, Event, subautomaton, supcon, sync  # noqa: E402
from peers import to_faudes  # noqa: E402

ROWS, COLS = 7, 10
RACKS = {12, 13, 15, 16, 18, 19, 32, 33, 35, 36, 38, 39, 52, 53, 55, 56, 58, 59}
WAITING, DELIVERED = 0, 71
MOVES = {1: (-1, 0), 3: (0, 1), 5: (1, 0), 7: (0, -1)}  # north east south west
TASKS = {1: (7, 32, 70), 2: (4, 18, 64), 3: (1, 38, 67)}


def neighbours(cell: int):
    r, c = divmod(cell - 1, COLS)
    for offset, (dr, dc) in MOVES.items():
        rr, cc = r + dr, c + dc
        if 0 <= rr < ROWS and 0 <= cc < COLS and rr * COLS + cc + 1 not in RACKS:
            yield offset, rr * COLS + cc + 1


def distances(src: int) -> dict[int, int]:
    dist = {src: 0}
    queue = deque([src])
    while queue:
        x = queue.popleft()
        for _, y in neighbours(x):
            if y not in dist:
                dist[y] = dist[x] + 1
                queue.append(y)
    return dist


def shortest_moves(a: int, b: int):
    """Moves (x, offset, y) that lie on some shortest path from a to b."""
    da, db = distances(a), distances(b)
    n = da[b]
    for x in da:
        if da[x] + db.get(x, n + 1) != n:
            continue
        for offset, y in neighbours(x):
            if da.get(y) == da[x] + 1 and da[y] + db.get(y, n + 1) == n:
                yield x, offset, y


def robot(k: int) -> Automaton:
    """Robot k's automaton; states are (leg, cell) so that a cell on both
    legs gives two states; labels are the cells."""
    start, item, goal = TASKS[k]
    above, below = item - COLS, item + COLS
    south = 10 * k + 5
    trans = [(("w", WAITING), south, ("a", start))]
    trans += [(("a", x), 10 * k + o, ("a", y)) for x, o, y in shortest_moves(start, above)]
    trans += [(("a", above), south, ("i", item)), (("i", item), south, ("b", below))]
    trans += [(("b", x), 10 * k + o, ("b", y)) for x, o, y in shortest_moves(below, goal)]
    trans += [(("b", goal), south, ("d", DELIVERED))]
    events = [Event(10 * k + o, True) for o in MOVES]
    g = Automaton.from_labelled(f"ROBOT{k}", events, ("w", WAITING), sorted(trans), [("d", DELIVERED)])
    return Automaton(g.name, g.events, g.delta, g.initial, g.marked, [cell for _, cell in g.state_labels])


def mutex_spec(plant: Automaton) -> Automaton:
    def safe(cells) -> bool:
        busy = [c for c in cells if c not in (WAITING, DELIVERED)]
        return len(busy) == len(set(busy))

    keep = [s for s in range(plant.num_states) if safe(plant.state_labels[s])]
    spec = subautomaton(plant, keep, name="SPEC")
    return Automaton("SPEC", spec.events, spec.delta, spec.initial, range(spec.num_states), spec.state_labels)


def median_times(fns: dict, repeat: int) -> dict:
    """``{name: (median seconds, last result)}``, the functions run in turn
    in every repetition so that a change of machine load hits all alike."""
    times: dict = {name: [] for name in fns}
    results: dict = {}
    for _ in range(repeat):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            results[name] = fn()
            times[name].append(time.perf_counter() - t0)
    return {name: (statistics.median(times[name]), results[name]) for name in fns}


def faudes_contenders(robots, spec):
    """libFAUDES' Parallel and SupCon on generators built (untimed) from ours."""
    try:
        import faudes
    except ImportError:
        return None
    fr = [to_faudes(faudes, g) for g in robots]
    fspec = to_faudes(faudes, spec)

    def parallel():
        p = fr[0]
        for g in fr[1:]:
            nxt = faudes.System()
            faudes.Parallel(p, g, nxt)
            p = nxt
        return p

    fplant = parallel()

    def synth():
        sup = faudes.Generator()
        faudes.SupCon(fplant, fspec, sup)
        return sup

    return parallel, synth, lambda gen: (gen.Size(), gen.TransRelSize())


def tct_contenders(robots, spec):
    """TCT's sync and supcon through pitct (file based, in a temporary folder)."""
    try:
        import pitct
    except ImportError:
        return None
    folder = tempfile.mkdtemp(prefix="tct-bench-")
    pitct.init(folder, overwrite=True)
    for g in list(robots) + [spec]:
        pitct.create(g.name, g.num_states, list(g.transitions()), sorted(g.marked))
    names = [g.name for g in robots]
    pitct.sync("PLANT", *names)

    def size(name):
        return pitct.statenum(name), pitct.transnum(name)

    return (lambda: pitct.sync("PLANT", *names) or "PLANT",
            lambda: pitct.supcon("SUPER", "PLANT", "SPEC") or "SUPER", size)


def report(peer, ours, theirs, size, plant, sup) -> None:
    (t_sync, _), (t_sup, _) = ours
    (p_sync, p_plant), (p_sup, p_result) = theirs
    p_plant, p_result = size(p_plant), size(p_result)
    print(f"{peer:<10} sync {p_sync * 1000:8.1f} ms   supcon {p_sup * 1000:8.1f} ms   "
          f"(plant {p_plant[0]}/{p_plant[1]}, supervisor {p_result[0]}/{p_result[1]})")
    print(f"{'ratio':<10} sync {t_sync / p_sync:8.2f} x    supcon {t_sup / p_sup:8.2f} x   (ours / {peer})")
    same = p_plant == (plant.num_states, plant.num_transitions) and p_result == (sup.num_states, sup.num_transitions)
    print(f"{'':<10} sizes {'agree' if same else 'DIFFER'} with {peer}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="repetitions for ours and libFAUDES (default 7)")
    ap.add_argument("--tct-repeat", type=int, default=3, help="repetitions for TCT, which is slow (default 3)")
    args = ap.parse_args(argv)
    robots = [robot(k) for k in (1, 2, 3)]
    print("robots:", ", ".join(f"{g.name} {g.num_states} states" for g in robots))
    plant = sync(*robots, name="PLANT")
    spec = mutex_spec(plant)
    fns = {"sync": lambda: sync(*robots, name="PLANT"), "supcon": lambda: supcon(plant, spec, name="SUPER")}
    fa = faudes_contenders(robots, spec)
    if fa:
        fns.update({"faudes sync": fa[0], "faudes supcon": fa[1]})
    t = median_times(fns, args.repeat)
    sup = t["supcon"][1]
    print(f"plant {plant.num_states} states {plant.num_transitions} transitions; "
          f"spec {spec.num_states} states; supervisor {sup.num_states} states {sup.num_transitions} transitions")
    print(f"ours       sync {t['sync'][0] * 1000:8.1f} ms   supcon {t['supcon'][0] * 1000:8.1f} ms   "
          f"(medians of {args.repeat})")
    ours = (t["sync"], t["supcon"])
    if fa:
        report("libFAUDES", ours, (t["faudes sync"], t["faudes supcon"]), fa[2], plant, sup)
    else:
        print("libFAUDES: not installed")
    tc = tct_contenders(robots, spec)
    if tc:
        tt = median_times({"sync": tc[0], "supcon": tc[1]}, args.tct_repeat)
        report("TCT/pitct", ours, (tt["sync"], tt["supcon"]), tc[2], plant, sup)
    else:
        print("TCT/pitct: not installed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
