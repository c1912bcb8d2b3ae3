"""Parse + check the largest spec in specs/: median time (target under 100 ms).

The peer, measured in the same run, is lark's LALR parse of the same text
alone (no positions pass, no checks), so the ratio shows what the front end
adds on top of the parser it is built on.

    python benchmarks/parse.py [--runs 30]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lookahead_dsl.semantics import check_text  # noqa: E402
from lookahead_dsl.syntax.grammar import lark_parser  # noqa: E402


def median_seconds(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=30)
    args = ap.parse_args()
    largest = max(sorted((ROOT / "specs").glob("*.des")), key=lambda p: p.stat().st_size)
    text = largest.read_text(encoding="utf-8")
    name = str(largest.relative_to(ROOT))
    parser = lark_parser()  # built once per process, as in the CLI; not timed
    model, diagnostics = check_text(text, name)
    assert model is not None, [d.render() for d in diagnostics]
    ours = median_seconds(lambda: check_text(text, name), args.runs)
    peer = median_seconds(lambda: parser.parse(text), args.runs)
    print(f"spec: {name} ({len(text):,} bytes, {len(text.splitlines())} lines)")
    print(f"parse+check median: {ours * 1000:.2f} ms over {args.runs} runs (target < 100 ms)")
    print(f"lark LALR parse alone (peer): {peer * 1000:.2f} ms; ratio {ours / peer:.2f}x")
    slowest = ours
    for spec in sorted((ROOT / "specs").glob("*.des")):
        rel = str(spec.relative_to(ROOT))
        body = spec.read_text(encoding="utf-8")
        t = median_seconds(lambda: check_text(body, rel), args.runs)
        slowest = max(slowest, t)
        print(f"  {rel}: {t * 1000:.2f} ms")
    return 0 if slowest < 0.1 else 1


if __name__ == "__main__":
    sys.exit(main())
