"""Constants, numbers and cell lists: ``const RACKS = 12..13 15``, ``32..35``."""

from __future__ import annotations

from ..diagnostics import Span, did_you_mean
from ..syntax.grammar import keywords
from typing import Sequence

from ..syntax.nodes import Area, ConstStmt, MutexCell, Num, Range, Statement
from .report import Report

# Expanding a range larger than this is surely a typo (and would eat memory).
MAX_RANGE = 100_000


class Values:
    """The constants of a file, and the evaluation of numbers and cell lists."""

    def __init__(self, report: Report) -> None:
        self.report = report
        self.constants: dict[str, tuple[list[int], bool, Span]] = {}  # name -> values, is list, where
        self.pending: dict[str, Span] = {}  # defined later in the file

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
            self.report.error("E106", f"`{name}` is a reserved word and cannot name a constant", span,
                              "choose another name, e.g. `" + name.upper() + "`")
            return
        if name in self.constants:
            first = self.constants[name][2]
            self.report.error("E105", f"constant `{name}` is defined twice", span,
                              notes=((first, "first defined here"),))
            return
        values = [v for v, _ in self.cells(cells)]
        single = len(cells) == 1 and isinstance(cells[0], Num)
        self.constants[name] = (values, not single, span)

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
            self.report.error("E107", f"`{num.name}` is a list of {len(values)} cells, not a number",
                              num.span, "use a constant that holds one number here")
            return None
        return values[0] if values else None

    def _lookup(self, num: Num) -> tuple[list[int], bool, Span] | None:
        assert num.name is not None
        if num.name in self.constants:
            return self.constants[num.name]
        if num.name in self.pending:
            self.report.error("E114", f"constant `{num.name}` is used before it is defined", num.span,
                              notes=((self.pending[num.name], "defined here"),))
            return None
        hint = did_you_mean(num.name, self.constants)
        self.report.error("E104", f"unknown constant `{num.name}`", num.span,
                          hint or "define it first: `const " + num.name + " = 12`")
        return None

    def cells(self, items: Sequence[MutexCell], areas: dict[str, int] | None = None) -> list[tuple[int, Span]]:
        """Expand numbers, ranges and list constants to (value, where) pairs."""
        out: list[tuple[int, Span]] = []
        for item in items:
            if isinstance(item, Area):
                if areas is not None:
                    out.append((areas[item.name], item.span))
            elif isinstance(item, Range):
                out.extend(self._range(item))
            elif item.name is not None:
                found = self._lookup(item)
                if found is not None:
                    out.extend((v, item.span) for v in found[0])
            else:
                out.append((item.literal, item.span))
        return out

    def _range(self, item: Range) -> list[tuple[int, Span]]:
        lo, hi = self.number(item.lo), self.number(item.hi)
        if lo is None or hi is None:
            return []
        if lo > hi:
            self.report.error("E108", f"the range {lo}..{hi} is empty", item.span,
                              f"write it low to high: `{hi}..{lo}`")
            return []
        if hi - lo >= MAX_RANGE:
            self.report.error("E113", f"the range {lo}..{hi} is too large ({hi - lo + 1} values)",
                              item.span)
            return []
        return [(v, item.span) for v in range(lo, hi + 1)]
