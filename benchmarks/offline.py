"""Offline synthesis of the paper's case study: ours against libFAUDES.

Both sides start from the same three robot automata.  Ours: the plant
(``sync``), the mutex spec and ``supcon`` (``compile_warehouse`` from given
robot models), and the whole pipeline from the model (robot models
included).  libFAUDES: ``Parallel`` of the robots and ``SupCon`` against
the same spec (handed over ready made: converting it is not timed).  Prints
the median of each over the runs and the ratio ours / libFAUDES (target:
at most 1.0x).

    python benchmarks/offline.py [--runs 7]
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lookahead_dsl.export.ads import write_ads  # noqa: E402
from lookahead_dsl.warehouse.plant import compile_warehouse  # noqa: E402
from lookahead_dsl.warehouse.robots import robot_models  # noqa: E402
from tests.case_study import case_study  # noqa: E402


def _quiet_import_faudes():
    """libFAUDES prints warnings about optional graphics modules on import."""
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            import faudes
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    return faudes


def to_faudes(faudes, g):
    gen = faudes.System()
    for label, ev in sorted(g.events.items()):
        (gen.InsControllableEvent if ev.controllable else gen.InsUncontrollableEvent)(f"e{label}")
    idx = [gen.InsState() for _ in range(g.num_states)]
    ev = {label: gen.EventIndex(f"e{label}") for label in g.events}
    if g.initial is not None:
        gen.SetInitState(idx[g.initial])
    for m in sorted(g.marked):
        gen.SetMarkedState(idx[m])
    for src, label, dst in g.transitions():
        gen.SetTransition(idx[src], ev[label], idx[dst])
    return gen


def median_time(work, runs: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(runs):
        clock = time.perf_counter()
        result = work()
        times.append(time.perf_counter() - clock)
    return statistics.median(times), result


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=7)
    args = p.parse_args()
    faudes = _quiet_import_faudes()
    model = case_study()
    robots = robot_models(model)
    ours_synth, compiled = median_time(lambda: compile_warehouse(model, robots=robots), args.runs)
    ours_all, _ = median_time(lambda: compile_warehouse(model), args.runs)
    gens = [to_faudes(faudes, rm.automaton) for rm in robots]
    spec = to_faudes(faudes, compiled.spec)

    def theirs():
        plant = faudes.System()
        faudes.Parallel(gens[0], gens[1], plant)
        faudes.Parallel(plant, gens[2], plant)
        sup = faudes.System()
        faudes.SupCon(plant, spec, sup)
        return plant, sup

    their_time, (plant, sup) = median_time(theirs, args.runs)
    folder = Path(tempfile.mkdtemp(prefix="offline-bench-"))

    def ours_files():
        done = compile_warehouse(model)
        for name, g in done.automata().items():
            write_ads(g, folder / f"{name}.ADS")

    def their_files():
        p, s = theirs()
        for name, g in (("PLANT", p), ("SPEC", spec), ("SUPER", s)):
            g.Write(str(folder / f"{name}.gen"))
        for k, g in enumerate(gens, 1):
            g.Write(str(folder / f"ROBOT{k}.gen"))

    ours_build, _ = median_time(ours_files, max(1, args.runs // 2))
    their_build, _ = median_time(their_files, max(1, args.runs // 2))
    shutil.rmtree(folder)
    assert plant.Size() == compiled.plant.num_states == 21_250
    assert sup.Size() == compiled.supervisor.num_states == 18_715
    print(f"case study: plant {plant.Size():,} states, supervisor {sup.Size():,} states "
          f"(both tools), median of {args.runs} runs")
    print(f"  ours  sync + spec + supcon         {ours_synth * 1000:8.1f} ms")
    print(f"  ours  from the model (all stages)  {ours_all * 1000:8.1f} ms")
    print(f"  libFAUDES Parallel + SupCon        {their_time * 1000:8.1f} ms")
    print(f"  ratio ours / libFAUDES: {ours_synth / their_time:.2f}x "
          f"(whole pipeline {ours_all / their_time:.2f}x; target <= 1.0x)")
    print(f"  build with files: ours (ADS) {ours_build * 1000:.1f} ms, "
          f"libFAUDES (.gen) {their_build * 1000:.1f} ms, ratio {ours_build / their_build:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
