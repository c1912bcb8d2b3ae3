"""Constants, numbers and cell lists: ``const RACKS = 12..13 15``, ``32..35``.

A list's size is counted before it is expanded: a constant or list holds at
most :data:`MAX_LIST_CELLS` cells and a spec's lists (automaton states
included) at most :data:`MAX_SPEC_CELLS` in all (E116), so constants that
double each other are refused at once, not after the memory is gone.
"""

from __future__ import annotations

from typing import Sequence

from ..diagnostics import Span
from ..syntax.grammar import keywords
from ..syntax.nodes import Area, ConstStmt, MutexCell, Num, Range, Statement
from .report import Report

# Expanding a range larger than this is surely a typo (and would eat memory).
MAX_RANGE = 100_000
MAX_LIST_CELLS = 1_000_000
MAX_SPEC_CELLS = 2_000_000


def reserve(report: Report, count: int, at: Span) -> bool:
    """Whether a list of ``count`` cells at ``at`` may be expanded (E116 if not);
    the spec's running total is kept on ``report``."""
    if count > MAX_LIST_CELLS:
        report.error(
            "E116",
            f"this list has {count:,} cells, more than the {MAX_LIST_CELLS:,} a list or constant may hold",
            at,
            "a warehouse has fewer cells: look for constants that repeat each other",
        )
        return False
    if report.expanded + count > MAX_SPEC_CELLS:
        report.error(
            "E116",
            f"this list's {count:,} cells take the spec's lists over {MAX_SPEC_CELLS:,} cells in all",
            at,
            "define a list once and use it where it is needed",
        )
        return False
    report.expanded += count
    return True


def list_span(items: Sequence) -> Span:
    """From the first item of a list to the end of its last."""
    first, last = items[0].span, items[-1].span
    return Span(first.file, first.line, first.col, last.end_line, last.end_col)


class Values:
    """The constants of a file, and the evaluation of numbers and cell lists."""

    def __init__(self, report: Report) -> None:
        self.report = report
        self.constants: dict[str, tuple[list[int], bool, Span]] = {}  # name -> values, is list, where
        self.pending: dict[str, Span] = {}  # defined later in the file
        self.refused: set[str] = set()  # constants too large to define (E116 said so)

    def declare_all(self, statements: list[Statement]) -> None:
        """Define every ``const`` in order; a constant may use earlier ones."""
        consts = [s for s in statements if isinstance(s, ConstStmt)]
        later = {s.name.text: s.name.span for s in consts}
        for s in consts:
            later.pop(s.name.text, None)
            self.pending = later
            self._define(s.name.text, s.name.span, s.cells)
        self.pending = {}

    def _define(self, name: str, span: Span, cells: Sequence[MutexCell]) -> None:
        if name in keywords():
            self.report.error(
                "E106",
                f"`{name}` is a reserved word and cannot name a constant",
                span,
                "choose another name, e.g. `" + name.upper() + "`",
            )
            return
        if name in self.constants:
            first = self.constants[name][2]
            self.report.error(
                "E105", f"constant `{name}` is defined twice", span, notes=((first, "first defined here"),)
            )
            return
        chunks = self._chunks(cells)
        if chunks is None:
            self.refused.add(name)
            return
        single = len(cells) == 1 and isinstance(cells[0], Num)
        self.constants[name] = ([v for chunk, _ in chunks for v in chunk], not single, span)

    def numeric(self) -> tuple[tuple[str, int], ...]:
        """The constants that are single numbers, sorted by name."""
        return tuple(sorted((n, v[0]) for n, (v, is_list, _) in self.constants.items() if not is_list and v))

    def number(self, num: Num) -> int | None:
        """The value of a number or a single-number constant (None after an error)."""
        if num.name is None:
            return num.value
        found = self._lookup(num)
        if found is None:
            return None
        values, is_list, _ = found
        if is_list:
            self.report.error(
                "E107",
                f"`{num.name}` is a list of {len(values)} cells, not a number",
                num.span,
                "use a constant that holds one number here",
            )
            return None
        return values[0] if values else None

    def _lookup(self, num: Num) -> tuple[list[int], bool, Span] | None:
        assert num.name is not None
        if num.name in self.constants:
            return self.constants[num.name]
        if num.name in self.refused:
            return None
        if num.name in self.pending:
            self.report.error(
                "E114",
                f"constant `{num.name}` is used before it is defined",
                num.span,
                notes=((self.pending[num.name], "defined here"),),
            )
            return None
        hint = self.report.suggest(num.name, self.constants)
        self.report.error(
            "E104", f"unknown constant `{num.name}`", num.span, hint or "define it first: `const " + num.name + " = 12`"
        )
        return None

    def cells(self, items: Sequence[MutexCell], areas: dict[str, int] | None = None) -> list[tuple[int, Span]]:
        """Expand numbers, ranges and list constants to (value, where) pairs."""
        chunks = self._chunks(items, areas)
        return [(v, span) for chunk, span in chunks for v in chunk] if chunks is not None else []

    def _size(self, items: Sequence[MutexCell]) -> int:
        """How many cells ``items`` expand to, found without expanding (or reporting)."""
        size = 0
        for item in items:
            if isinstance(item, Range):
                lo, hi = self._quiet(item.lo), self._quiet(item.hi)
                if lo is not None and hi is not None and 0 <= hi - lo < MAX_RANGE:
                    size += hi - lo + 1
            elif isinstance(item, Num) and item.name is not None:
                found = self.constants.get(item.name)
                size += len(found[0]) if found is not None else 0
            else:
                size += 1
        return size

    def _quiet(self, num: Num) -> int | None:
        if num.name is None:
            return num.value
        found = self.constants.get(num.name)
        return found[0][0] if found is not None and not found[1] and found[0] else None

    def _chunks(
        self, items: Sequence[MutexCell], areas: dict[str, int] | None = None
    ) -> list[tuple[Sequence[int], Span]] | None:
        """Each item's values and where it is, or None when the list is too large (E116)."""
        if items and not reserve(self.report, self._size(items), list_span(items)):
            return None
        out: list[tuple[Sequence[int], Span]] = []
        for item in items:
            if isinstance(item, Area):
                if areas is not None:
                    out.append(((areas[item.name],), item.span))
            elif isinstance(item, Range):
                out.append((self._range(item), item.span))
            elif item.name is not None:
                found = self._lookup(item)
                if found is not None:
                    out.append((found[0], item.span))
            else:
                out.append(((item.literal,), item.span))
        return out

    def _range(self, item: Range) -> Sequence[int]:
        lo, hi = self.number(item.lo), self.number(item.hi)
        if lo is None or hi is None:
            return ()
        if lo > hi:
            self.report.error(
                "E108", f"the range {lo}..{hi} is empty", item.span, f"write it low to high: `{hi}..{lo}`"
            )
            return ()
        if hi - lo >= MAX_RANGE:
            self.report.error("E113", f"the range {lo}..{hi} is too large ({hi - lo + 1} values)", item.span)
            return ()
        return range(lo, hi + 1)
