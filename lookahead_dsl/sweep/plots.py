"""A sweep's plots, as .png and .svg, the same bytes for the same results.

- ``delivered_rate``: the delivered rate against the lookahead N, one line
  per reading and guard, and per value of any other setting the sweep
  varies (the seeds pooled), one panel per spec (instances of one
  generator: their family) and robot count;
- ``decision_time``: per-decision time against the number of robots (the
  median over runs of each run's p50, dots, and of its p99, triangles),
  one line per reading and N, on a log scale;
- ``makespan``: makespan against its lower bound for every delivered run,
  one colour per guard, with the line makespan = lower bound.

matplotlib draws without a display (Agg) and without dates or version
strings in the files; the SVG ids come from a fixed salt.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from pathlib import Path
from statistics import median
from typing import Any, Mapping, Sequence

import matplotlib
from matplotlib.figure import Figure

__all__ = ["PLOTS", "write_plots"]

PLOTS = ("delivered_rate", "decision_time", "makespan")
STYLE: Any = {
    "svg.hashsalt": "lookahead-sweep",
    "svg.fonttype": "path",
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
}
METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None}}
MAX_PANELS = 12
SPLIT = ("attitude", "choice", "grow", "decompose")  # lines of their own where a sweep varies them

Row = Mapping[str, str]


def write_plots(rows: Sequence[Row], family: Mapping[str, str], folder: Path) -> list[Path]:
    """Draw the three plots into ``folder``; the files written."""
    written = []
    with matplotlib.rc_context(STYLE):
        for name, draw in (
            ("delivered_rate", _delivered_rate),
            ("decision_time", _decision_time),
            ("makespan", _makespan),
        ):
            fig = draw(rows, family)
            for fmt in ("png", "svg"):
                path = folder / f"{name}.{fmt}"
                fig.savefig(path, format=fmt, dpi=100, metadata=METADATA[fmt])
                written.append(path)
    return written


def _delivered_rate(rows: Sequence[Row], family: Mapping[str, str]) -> Figure:
    panels: dict[str, list[Row]] = defaultdict(list)
    for r in rows:
        panels[f"{_short(family.get(r['spec'], r['spec']))}, {r['robots']} robots"].append(r)
    if len(panels) > MAX_PANELS:
        panels = {"every spec": list(rows)}
    cols = min(3, len(panels)) or 1
    lines = (len(panels) + cols - 1) // cols or 1
    fig = Figure(figsize=(4.2 * cols, 3.2 * lines), layout="constrained")
    axes = fig.subplots(lines, cols, squeeze=False)
    varying = [a for a in SPLIT if len({r[a] for r in rows}) > 1]
    for ax, (title, group) in zip(axes.flat, panels.items()):
        series: dict[str, dict[int, list[bool]]] = defaultdict(lambda: defaultdict(list))
        for r in group:
            label = f"{r['reading']}, guard {r['guard']}" + "".join(f", {a} {r[a]}" for a in varying)
            series[label][int(r["lookahead"])].append(r["outcome"] == "delivered")
        for label in sorted(series):
            xs = sorted(series[label])
            ax.plot(xs, [sum(series[label][x]) / len(series[label][x]) for x in xs], marker="o", label=label)
            ax.set_xticks(xs)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("lookahead N")
        ax.set_ylabel("delivered rate")
        ax.set_ylim(-0.03, 1.03)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_axis_off()
    return fig


def _decision_time(rows: Sequence[Row], family: Mapping[str, str]) -> Figure:
    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = fig.subplots()
    series: dict[str, dict[int, list[Row]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        if r["decision_ms_p50"]:
            series[f"{r['reading']}, N = {r['lookahead']}"][int(r["robots"])].append(r)
    for k, label in enumerate(sorted(series)):
        xs = sorted(series[label])
        color = f"C{k % 10}"
        for column, style, marker in (("decision_ms_p50", "-", "o"), ("decision_ms_p99", "--", "^")):
            ys = [median(float(r[column]) for r in series[label][x]) for x in xs]
            ax.plot(
                xs,
                ys,
                style,
                marker=marker,
                color=color,
                label=f"{label}: {'p50' if column.endswith('p50') else 'p99'}",
            )
    ax.set_yscale("log")
    ax.set_xticks(sorted({x for by_robots in series.values() for x in by_robots}))
    ax.set_xlabel("robots")
    ax.set_ylabel("ms per decision (median over runs)")
    ax.set_title("decision time against robots")
    if series:
        ax.legend(fontsize=7)
    return fig


def _makespan(rows: Sequence[Row], family: Mapping[str, str]) -> Figure:
    fig = Figure(figsize=(5, 4.5), layout="constrained")
    ax = fig.subplots()
    points: dict[str, Counter[tuple[int, int]]] = defaultdict(Counter)
    for r in rows:
        if r["outcome"] == "delivered" and r["makespan"]:
            points[f"guard {r['guard']}"][(int(r["makespan_lower_bound"]), int(r["makespan"]))] += 1
    top = 1
    for label in sorted(points):
        spots = sorted(points[label])
        xs, ys = [x for x, _ in spots], [y for _, y in spots]
        top = max(top, *xs, *ys)
        runs = sum(points[label].values())
        ax.scatter(
            xs, ys, s=[10 + 30 * points[label][p] ** 0.5 for p in spots], alpha=0.5, label=f"{label} ({runs} runs)"
        )
    ax.plot([0, top], [0, top], color="black", linewidth=0.8, label="makespan = lower bound")
    ax.set_xlim(0, top * 1.05)
    ax.set_ylim(0, top * 1.05)
    ax.set_xlabel("lower bound (longest shortest route, grid moves)")
    ax.set_ylabel("makespan (grid moves, robots moving at once)")
    ax.set_title("makespan of delivered runs (marker area: runs)")
    ax.legend(fontsize=7)
    return fig


def _short(spec: str) -> str:
    """A spec column without its folders (``specs/a.des slack 2`` -> ``a.des slack 2``)."""
    return spec.replace("\\", "/").rsplit("/", 1)[-1]
