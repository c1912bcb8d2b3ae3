"""Reading the MovingAI grid benchmark formats: ``.map`` and ``.scen``.

A ``.map`` is four header lines (``type octile``, ``height H``, ``width W``,
``map``; height and width in either order) and then H rows of W characters:
``.``, ``G`` and ``S`` are free, ``@``, ``O``, ``T`` and ``W`` obstacles.  A
``.scen`` is ``version 1`` and then one agent a line, tab-separated: bucket,
map file, map width, map height, start x, start y, goal x, goal y, optimal
length (x the column, y the row, both from 0 at the top left).

Files are read bounded: a regular file of at most :data:`MAX_BYTES`
(:func:`~lookahead_dsl.diagnostics.read_limited`), a map of at most
:data:`MAX_CELLS` cells (more than a warehouse holds, so that a part of a
larger map can be cropped).  Every problem is a positioned diagnostic
(E940-E945), all of them collected, at most :data:`MAX_ERRORS` per file.

>>> grid = parse_map("type octile\\nheight 2\\nwidth 3\\nmap\\n..@\\n.T.\\n", "tiny.map")
>>> grid.height, grid.width, grid.free_count, grid.is_free(2, 0), grid.is_free(1, 1)
(2, 3, 4, False, False)
>>> agents = parse_scenario("version 1\\n0\\ttiny.map\\t3\\t2\\t0\\t0\\t2\\t1\\t3\\n", "t.scen", grid)
>>> agents[0].start, agents[0].goal, agents[0].optimal
((0, 0), (2, 1), 3.0)
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Sequence

from ..diagnostics import MAX_FILE_BYTES, Diagnostic, DiagnosticError, FileRefused, Span, read_limited

MAX_BYTES = MAX_FILE_BYTES  # 16 MiB; the largest published maps and scenarios are a few MB
MAX_CELLS = 4096 * 4096
MAX_ERRORS = 20
FREE = frozenset(".GS")
OBSTACLES = frozenset("@OTW")


@dataclass(frozen=True)
class GridMap:
    """A map: ``rows[y][x]`` is the character at column x, row y."""

    file: str
    height: int
    width: int
    rows: tuple[str, ...]

    def is_free(self, x: int, y: int) -> bool:
        return 0 <= x < self.width and 0 <= y < self.height and self.rows[y][x] in FREE

    @property
    def free_count(self) -> int:
        return sum(1 for row in self.rows for c in row if c in FREE)


@dataclass(frozen=True)
class Agent:
    """One scenario line (``line``: its 1-based line number)."""

    line: int
    bucket: int
    start: tuple[int, int]  # (x, y)
    goal: tuple[int, int]
    optimal: float


class _Report:
    """Collects a file's diagnostics (at most MAX_ERRORS)."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.found: list[Diagnostic] = []

    def error(self, code: str, message: str, line: int, col: int, width: int, hint: str | None = None) -> None:
        if len(self.found) < MAX_ERRORS:
            span = Span(self.file, line, col, line, col + max(1, width))
            self.found.append(Diagnostic(code, message, span, hint))

    def raise_any(self) -> None:
        if self.found:
            raise DiagnosticError(self.found)


def read_text(path: str, what: str) -> str:
    """A regular file of at most MAX_BYTES as text; E940 when it is not."""
    try:
        data = read_limited(path, MAX_BYTES)
    except FileRefused as exc:
        raise _unreadable(path, what, f"it {exc}") from None
    except OSError as exc:
        raise _unreadable(path, what, exc.strerror or str(exc)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[: exc.start].decode("utf-8", errors="replace").split("\n")
        line, col = len(before), len(before[-1]) + 1
        raise DiagnosticError(
            Diagnostic(
                "E940",
                f"`{path}` is not text (byte 0x{data[exc.start]:02x})",
                Span(path, line, col, line, col + 1),
                f"a MovingAI {what} file is plain ASCII text",
            )
        ) from None


def _unreadable(path: str, what: str, reason: str) -> DiagnosticError:
    return DiagnosticError(
        Diagnostic(
            "E940", f"cannot read the {what} file `{path}`: {reason}", None, f"give the path of a MovingAI .{what} file"
        )
    )


def read_map(path: str) -> GridMap:
    """The map in ``path``; :class:`DiagnosticError` with every problem."""
    return parse_map(read_text(path, "map"), path)


def read_scenario(path: str, grid: GridMap | None = None) -> list[Agent]:
    """The agents of the scenario in ``path``, checked against ``grid``."""
    return parse_scenario(read_text(path, "scen"), path, grid)


def _lines(text: str) -> list[str]:
    """The lines without their line ends (``\\n`` or ``\\r\\n``)."""
    lines = text.split("\n")
    if len(lines) > 1 and lines[-1] == "":  # the last line's end
        lines.pop()
    return [line.removesuffix("\r") for line in lines]


def parse_map(text: str, file: str = "<map>") -> GridMap:
    """A map from the text of a ``.map`` file (see the module docstring)."""
    report = _Report(file)
    lines = _lines(text)
    size = _map_header(lines, report)
    report.raise_any()
    height, width = size
    rows = lines[4 : 4 + height]
    for y, row in enumerate(rows):
        _map_row(row, y, width, report)
    if len(rows) < height:
        report.error(
            "E942",
            f"the map has {len(rows)} rows, the header says {height}",
            max(1, len(lines)),
            1,
            1,
            "give one line of `width` characters per row",
        )
    for number, extra in enumerate(lines[4 + height :], start=5 + height):
        if extra.strip():
            report.error(
                "E942", "text after the last row of the map", number, 1, len(extra), f"the header says height {height}"
            )
            break
    report.raise_any()
    return GridMap(file, height, width, tuple(rows))


def _map_header(lines: list[str], report: _Report) -> tuple[int, int]:
    """(height, width) from the four header lines."""
    head = (lines + [""] * 4)[:4]
    words = [line.split() for line in head]
    if words[0] != ["type", "octile"]:
        scenario = words[0][:1] == ["version"]
        report.error(
            "E941",
            f"expected `type octile`, found `{_shown(head[0])}`",
            1,
            1,
            len(head[0]),
            "this is a scenario: give the .map file first, then the .scen"
            if scenario
            else "a MovingAI map starts with the line `type octile`",
        )
        return 0, 0
    found: dict[str, int] = {}
    for number in (2, 3):
        parts = words[number - 1]
        if len(parts) != 2 or parts[0] not in ("height", "width") or parts[0] in found:
            want = " or ".join(k for k in ("height", "width") if k not in found)
            report.error(
                "E941",
                f"expected `{want} N`, found `{_shown(head[number - 1])}`",
                number,
                1,
                len(head[number - 1]),
                "lines 2 and 3 are `height H` and `width W`",
            )
            continue
        value = _whole(parts[1])
        col = head[number - 1].index(parts[1], len(parts[0])) + 1
        if value is None or value < 1:
            report.error(
                "E941",
                f"{parts[0]} `{_shown(parts[1])}` is not a whole number of at least 1",
                number,
                col,
                len(parts[1]),
                f"write the map's {parts[0]} in cells, e.g. `{parts[0]} 63`",
            )
            continue
        found[parts[0]] = value
    if words[3] != ["map"]:
        report.error(
            "E941", f"expected `map`, found `{_shown(head[3])}`", 4, 1, len(head[3]), "line 4 is `map`; the rows follow"
        )
    height, width = found.get("height", 0), found.get("width", 0)
    if height and width and height * width > MAX_CELLS:
        report.error(
            "E941",
            f"a map of {height} x {width} cells is larger than {MAX_CELLS:,} cells",
            2,
            1,
            len(head[1]),
            f"maps of up to {MAX_CELLS:,} cells are read",
        )
    return height, width


def _map_row(row: str, y: int, width: int, report: _Report) -> None:
    number = 5 + y
    for x, char in enumerate(row[:width]):
        if char not in FREE and char not in OBSTACLES:
            report.error(
                "E942",
                f"unknown map character `{_shown(char)}` at x {x}, y {y}",
                number,
                x + 1,
                1,
                "free cells are `.`, `G` or `S`; obstacles `@`, `O`, `T` or `W`",
            )
            return
    if len(row) != width:
        report.error(
            "E942",
            f"row y {y} has {len(row)} characters, the header says width {width}",
            number,
            min(len(row), width) + 1,
            1,
            "give every row `width` characters",
        )


def parse_scenario(text: str, file: str = "<scen>", grid: GridMap | None = None) -> list[Agent]:
    """The agents of a ``.scen`` file, in file order; with ``grid``, their
    map size must be the grid's and every start and goal a free cell."""
    report = _Report(file)
    lines = _lines(text)
    first = lines[0] if lines else ""
    version = first.split()
    if len(version) != 2 or version[0] != "version" or _number(version[1]) is None:
        report.error(
            "E943",
            f"expected `version 1`, found `{_shown(first)}`",
            1,
            1,
            len(first),
            "a MovingAI scenario starts with the line `version 1`",
        )
    agents = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        agent = _agent(line, number, grid, report)
        if agent is not None:
            agents.append(agent)
    report.raise_any()
    return agents


# The scenario columns, for messages.
_COLUMNS = ("bucket", "map", "map width", "map height", "start x", "start y", "goal x", "goal y", "optimal length")


def _agent(line: str, number: int, grid: GridMap | None, report: _Report) -> Agent | None:
    fields = _fields(line)
    if len(fields) != 9:
        report.error(
            "E944",
            f"a scenario line has 9 tab-separated fields, this one {len(fields)}",
            number,
            1,
            len(line),
            "bucket, map, width, height, start x, start y, goal x, goal y, length",
        )
        return None
    values: list[int] = []
    for index in (0, 2, 3, 4, 5, 6, 7):
        col, word = fields[index]
        value = _whole(word)
        if value is None:
            report.error("E944", f"{_COLUMNS[index]} `{_shown(word)}` is not a whole number", number, col, len(word))
            return None
        values.append(value)
    col, word = fields[8]
    optimal = _number(word)
    if optimal is None:
        report.error("E944", f"optimal length `{_shown(word)}` is not a number", number, col, len(word))
        return None
    bucket, width, height, sx, sy, gx, gy = values
    if grid is not None and not _fits(fields, number, (width, height), ((sx, sy), (gx, gy)), grid, report):
        return None
    return Agent(number, bucket, (sx, sy), (gx, gy), optimal)


def _fits(
    fields: Sequence[tuple[int, str]],
    number: int,
    size: tuple[int, int],
    ends: tuple[tuple[int, int], tuple[int, int]],
    grid: GridMap,
    report: _Report,
) -> bool:
    """The line's map size is the grid's and its start and goal are free cells."""
    for index, value, want in ((2, size[0], grid.width), (3, size[1], grid.height)):
        if value != want:
            col, word = fields[index]
            report.error(
                "E945",
                f"{_COLUMNS[index]} {value} does not match the map's {want}",
                number,
                col,
                len(word),
                f"use the scenario of `{os.path.basename(grid.file)}`",
            )
            return False
    for name, (x, y), index in (("start", ends[0], 4), ("goal", ends[1], 6)):
        if not grid.is_free(x, y):
            col = fields[index][0]
            end = fields[index + 1][0] + len(fields[index + 1][1])
            what = (
                "outside the map"
                if not (0 <= x < grid.width and 0 <= y < grid.height)
                else f"an obstacle `{grid.rows[y][x]}`"
            )
            report.error(
                "E945",
                f"the {name} ({x}, {y}) is {what}",
                number,
                col,
                end - col,
                "starts and goals lie on free cells (`.`)",
            )
            return False
    return True


def _fields(line: str) -> list[tuple[int, str]]:
    """(1-based column, text) of each field: tab-separated, or, for a line
    without tabs, separated by spaces."""
    sep = "\t" if "\t" in line else " "
    out, col = [], 1
    for part in line.split(sep):
        if sep == "\t" or part:
            out.append((col, part.strip()))
        col += len(part) + 1
    return out


def _whole(word: str) -> int | None:
    return int(word) if word.isascii() and word.isdigit() and len(word) < 10 else None


def _number(word: str) -> float | None:
    try:
        value = float(word)
    except ValueError:
        return None
    return value if math.isfinite(value) and value >= 0 else None


def _shown(text: str) -> str:
    """Text for a message: control characters as U+FFFD, at most 40 characters."""
    clean = "".join(c if c.isprintable() else " " if c == "\t" else "\ufffd" for c in text)
    return clean if len(clean) <= 40 else clean[:39] + "…"
