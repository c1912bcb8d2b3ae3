"""Offline synthesis of a warehouse spec: ours against libFAUDES.

Both sides start from the same three robot automata.  Ours: the plant
(``sync``), the mutex spec and ``supcon`` (``compile_warehouse`` from given
robot models), and the whole pipeline from the model (robot models
included).  libFAUDES: ``Parallel`` of the robots and ``SupCon`` against
the same spec (handed over ready made: converting it is not timed).  Prints
the median of each over the runs and the ratio ours / libFAUDES (target:
at most 1.0x).

    python benchmarks/offline.py [--runs 7] [--spec specs/paper_case_study.des]
"""

from __future__ import annotations

import argparse
import gc
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from peers import stdout_silenced, to_faudes  # noqa: E402

from lookahead_dsl.api import load  # noqa: E402
from lookahead_dsl.formats.ads import write_ads  # noqa: E402
from lookahead_dsl.warehouse.plant import compile_warehouse  # noqa: E402
from lookahead_dsl.warehouse.robots import robot_models  # noqa: E402


def _quiet_import_faudes():
    """libFAUDES prints warnings about optional graphics modules on import."""
    with stdout_silenced():
        import faudes
    return faudes


def median_times(works: dict, runs: int) -> tuple[dict[str, float], dict[str, object]]:
    """Median seconds of each piece of work, run interleaved (one warm-up
    round first) so that a busy machine slows every side alike; the heap is
    collected before each, so no side pays for another's garbage."""
    times: dict[str, list[float]] = {k: [] for k in works}
    results: dict[str, object] = {}
    for round_ in range(runs + 1):
        for key, work in works.items():
            gc.collect()  # start every side with the same clean heap
            clock = time.perf_counter()
            results[key] = work()
            if round_:
                times[key].append(time.perf_counter() - clock)
    return {k: statistics.median(v) for k, v in times.items()}, results


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=7)
    p.add_argument(
        "--spec",
        default=str(ROOT / "specs" / "paper_case_study.des"),
        help="a warehouse spec (default: the paper's case study)",
    )
    args = p.parse_args()
    faudes = _quiet_import_faudes()
    model = load(args.spec)
    robots = robot_models(model)
    compiled = compile_warehouse(model, robots=robots)
    gens = [to_faudes(faudes, rm.automaton) for rm in robots]
    spec = to_faudes(faudes, compiled.spec)
    folder = Path(tempfile.mkdtemp(prefix="offline-bench-"))

    def theirs():
        plant = faudes.System()
        faudes.Parallel(gens[0], gens[1], plant)
        for gen in gens[2:]:
            faudes.Parallel(plant, gen, plant)
        sup = faudes.System()
        faudes.SupCon(plant, spec, sup)
        return plant, sup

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

    t, results = median_times(
        {
            "ours": lambda: compile_warehouse(model, robots=robots),
            "ours_all": lambda: compile_warehouse(model),
            "theirs": theirs,
        },
        args.runs,
    )
    ours_synth, ours_all, their_time = t["ours"], t["ours_all"], t["theirs"]
    plant, sup = results["theirs"]
    files, _ = median_times({"ours": ours_files, "theirs": their_files}, max(1, args.runs // 2))
    ours_build, their_build = files["ours"], files["theirs"]
    shutil.rmtree(folder)
    assert plant.Size() == compiled.plant.num_states
    assert sup.Size() == compiled.supervisor.num_states
    assert faudes.LanguageEquality(sup, to_faudes(faudes, compiled.supervisor))
    print(
        f"{Path(args.spec).name}: plant {plant.Size():,} states, supervisor {sup.Size():,} states "
        f"(both tools), median of {args.runs} runs"
    )
    print(f"  ours  sync + spec + supcon         {ours_synth * 1000:8.1f} ms")
    print(f"  ours  from the model (all stages)  {ours_all * 1000:8.1f} ms")
    print(f"  libFAUDES Parallel + SupCon        {their_time * 1000:8.1f} ms")
    print(
        f"  ratio ours / libFAUDES: {ours_synth / their_time:.2f}x "
        f"(whole pipeline {ours_all / their_time:.2f}x; target <= 1.0x)"
    )
    print(
        f"  build with files: ours (ADS) {ours_build * 1000:.1f} ms, "
        f"libFAUDES (.gen) {their_build * 1000:.1f} ms, ratio {ours_build / their_build:.2f}x"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
