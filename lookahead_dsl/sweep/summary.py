"""summary.csv: one row per combination of the settings, over its seeds.

A combination is a row's key without the seed; the instances of one
generator count as one spec (their family, e.g. ``random 6x8``), so a
combination's runs are its instances times its seeds.  Rates are over all
runs; makespan, its ratio to the lower bound and the sum of costs are
medians over the delivered runs; the other figures are medians over every
run that finished (not those over the budget).
"""

from __future__ import annotations

import csv
import io
from statistics import median
from typing import Mapping, Sequence

from .plan import AXES

__all__ = ["SUMMARY_COLUMNS", "combinations", "summary_text"]

GROUP = ("spec", "robots", *AXES)
SUMMARY_COLUMNS = GROUP + (
    "runs",
    "delivered",
    "blocked",
    "over_budget",
    "errors",
    "delivered_rate",
    "blocked_rate",
    "events_median",
    "makespan_median",
    "makespan_lower_bound_median",
    "makespan_ratio_median",
    "sum_of_costs_median",
    "max_sup_states_median",
    "rescue_moves_median",
    "decision_ms_p50_median",
    "decision_ms_p99_median",
    "decision_ms_max_max",
    "seconds_median",
)


def combinations(
    rows: Sequence[Mapping[str, str]], family: Mapping[str, str]
) -> dict[tuple[str, ...], list[Mapping[str, str]]]:
    """Rows by combination (``family`` maps a spec column to its family), in first-seen order."""
    groups: dict[tuple[str, ...], list[Mapping[str, str]]] = {}
    for row in rows:
        key = (family.get(row["spec"], row["spec"]),) + tuple(row[c] for c in GROUP[1:])
        groups.setdefault(key, []).append(row)
    return groups


def summary_text(rows: Sequence[Mapping[str, str]], family: Mapping[str, str]) -> str:
    buf = io.StringIO()
    out = csv.writer(buf, lineterminator="\n")
    out.writerow(SUMMARY_COLUMNS)
    for key, group in combinations(rows, family).items():
        out.writerow(key + _figures(group))
    return buf.getvalue()


def _figures(group: Sequence[Mapping[str, str]]) -> tuple[str, ...]:
    n = len(group)
    count = {o: sum(1 for r in group if r["outcome"] == o) for o in ("delivered", "blocked", "budget", "error")}
    delivered = [r for r in group if r["outcome"] == "delivered"]
    finished = [r for r in group if r["outcome"] in ("delivered", "blocked", "stopped")]
    ratios = [
        int(r["makespan"]) / int(r["makespan_lower_bound"])
        for r in delivered
        if r["makespan"] and int(r["makespan_lower_bound"] or 0) > 0
    ]
    return (
        str(n),
        str(count["delivered"]),
        str(count["blocked"]),
        str(count["budget"]),
        str(count["error"]),
        _rate(count["delivered"], n),
        _rate(count["blocked"], n),
        _median(finished, "events"),
        _median(delivered, "makespan"),
        _median(group, "makespan_lower_bound"),
        _number(median(ratios)) if ratios else "",
        _median(delivered, "sum_of_costs"),
        _median(finished, "max_sup_states"),
        _median(finished, "rescue_moves"),
        _median(finished, "decision_ms_p50"),
        _median(finished, "decision_ms_p99"),
        _maximum(finished, "decision_ms_max"),
        _median(finished, "seconds"),
    )


def _values(rows: Sequence[Mapping[str, str]], column: str) -> list[float]:
    return [float(r[column]) for r in rows if r[column] != ""]


def _median(rows: Sequence[Mapping[str, str]], column: str) -> str:
    values = _values(rows, column)
    return _number(median(values)) if values else ""


def _maximum(rows: Sequence[Mapping[str, str]], column: str) -> str:
    values = _values(rows, column)
    return _number(max(values)) if values else ""


def _rate(part: int, whole: int) -> str:
    return f"{part / whole:.4f}" if whole else ""


def _number(x: float) -> str:
    """Whole numbers as such, others to four decimals."""
    return str(int(x)) if float(x).is_integer() else f"{x:.4f}"
