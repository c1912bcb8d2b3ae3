"""An independent check of a host run from its log alone: who held which cell.

It reads the run log (docs/host.md) and nothing of the host's fleet: every
robot starts in the waiting area; a ``permit`` makes its robot hold its
``to`` as well as its ``from`` (a moving robot holds both cells); the
``done`` of that permit releases the ``from``; a ``busy`` fault releases the
``to``.  The rule kept: a permit's ``from`` is where its robot stands, its
``to`` a grid neighbour of it, and neither cell is held by another robot;
every ``done`` is for the permit under way and ends at its ``to``.  The
waiting area and the delivery hold any number of robots.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from lookahead_dsl.host.journal import read_journal


@dataclass
class LogCheck:
    """What the log shows (see :func:`check_log`)."""

    events: int = 0
    permits: int = 0
    records: int = 0
    bytes: int = 0
    most_moving: int = 0  # permits under way at once, at most
    outcome: str | None = None
    delivered: set[int] = field(default_factory=set)
    violations: list[str] = field(default_factory=list)

    @property
    def bytes_per_event(self) -> float:
        return self.bytes / self.events if self.events else 0.0


def _neighbours(a: int, b: int, cols: int) -> bool:
    if abs(a - b) == cols:
        return True
    return abs(a - b) == 1 and (min(a, b) - 1) // cols == (max(a, b) - 1) // cols


def check_log(path: str | Path, cols: int, waiting: int, delivery: int) -> LogCheck:
    """Replay log ``path`` of a run on a grid ``cols`` wide and check the rule
    (see the module docstring); violations are listed, not raised."""
    out = LogCheck(bytes=Path(path).stat().st_size)
    stands: dict[int, int] = {}  # robot -> cell
    moving: dict[int, tuple[int, int, int]] = {}  # robot -> (seq, from, to)
    holder: dict[int, int] = {}  # grid cell -> robot
    for rec in read_journal(path):
        out.records += 1
        rid = rec.get("robot")
        if rec.kind == "permit":
            out.permits += 1
            _permit(out, rec, stands, moving, holder, cols, (waiting, delivery))
        elif rec.kind == "done":
            _done(out, rec, stands, moving, holder)
            if rec["cell"] == delivery:
                out.delivered.add(rid)
        elif rec.kind == "fault" and rid in moving:
            seq, src, dst = moving.pop(rid)
            if rec["reason"] == "busy" and holder.get(dst) == rid and dst != src:
                del holder[dst]
        elif rec.kind == "end":
            out.outcome = rec["outcome"]
    return out


def _permit(out: LogCheck, rec, stands, moving, holder, cols: int, exempt: tuple[int, int]) -> None:
    rid, src, dst = rec["robot"], rec["from"], rec["to"]
    where = stands.get(rid, exempt[0])
    if rid in moving:
        out.violations.append(f"line {rec.index}: robot {rid} given a permit while moving")
    if src != where:
        out.violations.append(f"line {rec.index}: robot {rid} permitted from {src} but stands at {where}")
    if src not in exempt and dst not in exempt and not _neighbours(src, dst, cols):
        out.violations.append(f"line {rec.index}: {src} -> {dst} is not a move to a neighbour")
    for cell in (src, dst):
        other = holder.get(cell)
        if cell not in exempt and other is not None and other != rid:
            out.violations.append(f"line {rec.index}: robot {rid} permitted into {cell}, held by robot {other}")
    moving[rid] = (rec["seq"], src, dst)
    for cell in (src, dst):
        if cell not in exempt:
            holder[cell] = rid
    out.most_moving = max(out.most_moving, len(moving))


def _done(out: LogCheck, rec, stands, moving, holder) -> None:
    rid = rec["robot"]
    got = moving.pop(rid, None)
    if got is None or got[0] != rec["seq"] or got[2] != rec["cell"]:
        out.violations.append(f"line {rec.index}: done {rec['seq']} of robot {rid} is not its move under way")
        return
    out.events += 1
    _, src, dst = got
    if holder.get(src) == rid and src != dst:
        del holder[src]
    stands[rid] = dst
