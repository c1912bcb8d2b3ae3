"""Kernel benchmark: sync and supcon on the paper's 3-robot warehouse plant.

Builds three robot automata on a 7 x 10 grid (shortest paths, as in the
paper's eq. (1)-(3)), their synchronous product (about 21,000 states) and the
mutual-exclusion specification (the plant minus states where two robots share
a cell other than 0 and 71, all marked), then times, in the same run,

- ours: ``sync`` of the robots and ``supcon(plant, spec)``;
- libFAUDES: ``faudes.Parallel`` and ``faudes.SupCon`` on the same automata
  (converted before timing);
- TCT through ``pitct`` (``sync``, ``supcon``; file based), if installed.

Then TCT's other procedures, each on one instance from the same automata,
ours beside libFAUDES' counterpart and TCT's:

- ``minstate`` of the plant (libFAUDES ``StateMin``);
- ``project`` of the plant erasing robot 3's moves (``Project``; ours is
  minimal, libFAUDES' result is compared after ``StateMin``, untimed);
- ``complement`` of the supervisor (``LanguageComplement``);
- ``supnorm`` of the spec w.r.t. the plant, robot 3's moves north unobserved
  (libFAUDES: the defining formula with its own operations, as the tests);
- ``supreduce`` of the 2-robot supervisor (``SupReduce``, run in a child
  process: it crashes on some inputs);
- ``natobs`` of the plant onto the robots' moves south
  (``NaturalObserverExtension``).

Prints the medians of several repetitions (ours and libFAUDES run in turn in
each repetition, so load changes hit both alike), our/peer ratios, and
whether the sizes agree.  Run from the repository root:
``python benchmarks/kernel.py [--repeat N] [--tct-repeat M] [--procedure-repeat K]``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import sys
import tempfile
import time
from collections import deque
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from peers import faudes_events, faudes_supnorm, stdout_silenced, to_faudes  # noqa: E402

from lookahead_dsl.automata import (  # noqa: E402
    Automaton,
    Event,
    complement,
    minstate,
    natobs,
    project,
    subautomaton,
    supcon,
    supnorm,
    supreduce,
    sync,
)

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

    return (
        lambda: pitct.sync("PLANT", *names) or "PLANT",
        lambda: pitct.supcon("SUPER", "PLANT", "SPEC") or "SUPER",
        size,
    )


def report(peer, ours, theirs, size, plant, sup) -> None:
    (t_sync, _), (t_sup, _) = ours
    (p_sync, p_plant), (p_sup, p_result) = theirs
    p_plant, p_result = size(p_plant), size(p_result)
    print(
        f"{peer:<10} sync {p_sync * 1000:8.1f} ms   supcon {p_sup * 1000:8.1f} ms   "
        f"(plant {p_plant[0]}/{p_plant[1]}, supervisor {p_result[0]}/{p_result[1]})"
    )
    print(f"{'ratio':<10} sync {t_sync / p_sync:8.2f} x    supcon {t_sup / p_sup:8.2f} x   (ours / {peer})")
    same = p_plant == (plant.num_states, plant.num_transitions) and p_result == (sup.num_states, sup.num_transitions)
    print(f"{'':<10} sizes {'agree' if same else 'DIFFER'} with {peer}")


# --- TCT's other procedures ----------------------------------------------------


def procedure_instances(robots, plant, spec, sup) -> list[tuple]:
    """``(procedure, instance, ours, inputs)``: ``ours`` runs our procedure
    and returns (size, result); ``inputs`` names the automata the peers get."""
    r3 = sorted(robots[2].events)
    south = [15, 25, 35]
    pair = sync(robots[0], robots[1], name="PAIR")
    pair_sup = supcon(pair, mutex_spec(pair), name="PAIRSUP")
    return [
        ("minstate", f"plant, {plant.num_states:,} states", lambda: minstate(plant), {"G": plant}),
        ("project", "plant, robot 3's moves erased", lambda: project(plant, r3), {"G": plant, "null": r3}),
        ("complement", f"supervisor, {sup.num_states:,} states", lambda: complement(sup), {"G": sup}),
        (
            "supnorm",
            "spec, plant; robot 3 north unobserved",
            lambda: supnorm(spec, plant, [31]),
            {"E": spec, "G": plant, "null": [31]},
        ),
        (
            "supreduce",
            f"2-robot supervisor, {pair_sup.num_states:,} states",
            lambda: supreduce(pair, pair_sup),
            {"G": pair, "S": pair_sup},
        ),
        ("natobs", "plant onto the moves south", lambda: natobs(plant, south), {"G": plant, "image": south}),
    ]


def _size(result) -> str:
    if isinstance(result, tuple):  # natobs: (observer, image)
        return f"{result[0].num_states} states, image {len(result[1])} events"
    return f"{result.num_states} states"


def faudes_procedure(faudes, name: str, inputs: dict):
    """``(run, size)`` for libFAUDES' counterpart on generators built now
    (untimed): ``run()`` does the timed work, ``size(result)`` describes it."""
    g = to_faudes(faudes, inputs["G"])
    labels = sorted(inputs["G"].events)
    sigma = faudes_events(faudes, labels)
    if name == "minstate":
        return lambda: _call(faudes, faudes.StateMin, g), lambda r: f"{r.Size()} states"
    if name == "project":
        kept = faudes_events(faudes, [l for l in labels if l not in inputs["null"]])
        return lambda: _call(faudes, faudes.Project, g, kept), lambda r: f"{_minimal(faudes, r)} states (StateMin)"
    if name == "complement":
        return lambda: _call(faudes, faudes.LanguageComplement, g, sigma), lambda r: f"{r.Size()} states"
    if name == "supnorm":
        e = to_faudes(faudes, inputs["E"])
        return (
            lambda: faudes_supnorm(faudes, e, g, labels, inputs["null"]),
            lambda r: f"{_minimal(faudes, r)} states (StateMin)",
        )
    if name == "natobs":

        def extend():
            image = faudes_events(faudes, inputs["image"])
            faudes.NaturalObserverExtension(g, image)
            return image

        return extend, lambda image: f"image {image.Size()} events"
    return None


def _call(faudes, fn, *args):
    out = faudes.Generator()
    fn(*args, out)
    return out


def _minimal(faudes, gen) -> int:
    small = faudes.Generator()
    faudes.StateMin(gen, small)
    return small.Size()


def _faudes_supreduce_child(folder: str, repeat: int, queue) -> None:
    """libFAUDES' SupReduce on G.gen and S.gen, in a process of its own."""
    with stdout_silenced():
        import faudes
    plant, sup = faudes.System(f"{folder}/G.gen"), faudes.System(f"{folder}/S.gen")
    times, size = [], 0
    for _ in range(repeat):
        out = faudes.System()
        t0 = time.perf_counter()
        faudes.SupReduce(plant, sup, out)
        times.append(time.perf_counter() - t0)
        size = out.Size()
    queue.put((statistics.median(times), f"{size} states"))


def faudes_supreduce(inputs: dict, repeat: int):
    """``(median seconds, size)`` of libFAUDES' SupReduce, or None when it
    crashes (it does on some supervisors)."""
    from lookahead_dsl.formats import write_gen

    folder = tempfile.mkdtemp(prefix="supreduce-")
    write_gen(inputs["G"], f"{folder}/G.gen")
    write_gen(inputs["S"], f"{folder}/S.gen")
    queue: multiprocessing.Queue = multiprocessing.Queue()
    child = multiprocessing.Process(target=_faudes_supreduce_child, args=(folder, repeat, queue))
    child.start()
    child.join()
    return queue.get() if child.exitcode == 0 else None


def tct_procedure(pitct, name: str, inputs: dict):
    """``run()`` for TCT's procedure through pitct (files made untimed)."""
    folder = tempfile.mkdtemp(prefix="tct-proc-")
    pitct.init(folder, overwrite=True)
    for key in ("G", "E", "S"):
        if key in inputs:
            g = inputs[key]
            pitct.create(key, g.num_states, list(g.transitions()), sorted(g.marked))
    runs = {
        "minstate": lambda: pitct.minstate("OUT", "G"),
        "project": lambda: pitct.project("OUT", "G", inputs.get("null", [])),
        "complement": lambda: pitct.complement("OUT", "G", []),
        "supnorm": lambda: pitct.supnorm("OUT", "G", "E", inputs.get("null", [])),
        "natobs": lambda: pitct.natobs("OUT", "EXT", "G", inputs.get("image", [])),
    }
    if name == "supreduce":
        pitct.condat("DAT", "G", "S")
        runs["supreduce"] = lambda: pitct.supreduce("OUT", "G", "S", "DAT")
    run = runs[name]
    return run, lambda _: f"{pitct.statenum('OUT')} states"


def report_procedures(robots, plant, spec, sup, repeat: int, tct_repeat: int) -> None:
    with stdout_silenced():
        try:
            import faudes
        except ImportError:
            faudes = None
    try:
        import pitct
    except ImportError:
        pitct = None
    print(
        f"\n{'procedure':<11}{'instance':<40}{'ours ms':>10}{'libFAUDES':>11}{'ratio':>7}{'TCT ms':>10}"
        f"{'ratio':>7}  results: ours | libFAUDES | TCT"
    )
    for name, instance, ours, inputs in procedure_instances(robots, plant, spec, sup):
        fns = {"ours": ours}
        peer = faudes_procedure(faudes, name, inputs) if faudes is not None else None
        if peer:
            fns["faudes"] = peer[0]
        t = median_times(fns, repeat)
        if name == "supreduce" and faudes is not None:
            child = faudes_supreduce(inputs, repeat)
            t["faudes"] = (child[0], None) if child else (None, None)
            shown = child[1] if child else "crashed"
            peer = (None, lambda _, shown=shown: shown)
        tct = tct_procedure(pitct, name, inputs) if pitct is not None else None
        tt = median_times({"tct": tct[0]}, tct_repeat)["tct"] if tct else None
        print(_procedure_row(name, instance, t, peer, tt, tct))


def _procedure_row(name, instance, t, peer, tt, tct) -> str:
    ours_s, ours_r = t["ours"]
    cells = f"{name:<11}{instance:<40}{ours_s * 1000:>10.1f}"
    faudes_s = t.get("faudes", (None, None))[0]
    cells += f"{faudes_s * 1000:>11.1f}{ours_s / faudes_s:>7.2f}" if faudes_s else f"{'-':>11}{'-':>7}"
    cells += f"{tt[0] * 1000:>10.1f}{ours_s / tt[0]:>7.2f}" if tt else f"{'-':>10}{'-':>7}"
    theirs = peer[1](t["faudes"][1]) if peer else "-"
    return cells + f"  {_size(ours_r)} | {theirs} | {tct[1](None) if tct else '-'}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="repetitions for ours and libFAUDES (default 7)")
    ap.add_argument("--tct-repeat", type=int, default=3, help="repetitions for TCT, which is slow (default 3)")
    ap.add_argument(
        "--procedure-repeat", type=int, default=3, help="repetitions for TCT's other procedures (default 3)"
    )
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
    print(
        f"plant {plant.num_states} states {plant.num_transitions} transitions; "
        f"spec {spec.num_states} states; supervisor {sup.num_states} states {sup.num_transitions} transitions"
    )
    print(
        f"ours       sync {t['sync'][0] * 1000:8.1f} ms   supcon {t['supcon'][0] * 1000:8.1f} ms   "
        f"(medians of {args.repeat})"
    )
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
    report_procedures(robots, plant, spec, sup, args.procedure_repeat, min(args.procedure_repeat, args.tct_repeat))
    return 0


if __name__ == "__main__":
    sys.exit(main())
