"""The specs the host tests serve, as models, while ``api.load`` is not in this tree.

A stopgap reader for the few simple files the host tests use (grid, storage
ranges, one-task robots with optional tokens, the lookahead line, the host
block); with the language front end present, the real loader is used.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

from lookahead_dsl.semantics.model import Host, Lookahead, Model, Mutex, Rack, Robot, Task, Warehouse

ROOT = Path(__file__).resolve().parent.parent


def _cells(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split():
        a, _, b = part.partition("..")
        out += list(range(int(a), int(b or a) + 1))
    return out


def fallback_model(path: str) -> Model:
    """The model of one of the host tests' simple spec files."""
    file = Path(path) if Path(path).is_absolute() else ROOT / path
    if not file.exists() and file.name == "paper_case_study.des":
        from firmware_support import case_study_model  # the language branch brings the file

        return replace(case_study_model(str(path)), mutex=(Mutex(),), host=Host())
    text = re.sub(r"#.*", "", file.read_text())
    rows, cols = map(int, re.search(r"grid\s+(\d+)\s*x\s*(\d+)", text).groups())
    storage = re.search(r"storage((?:\s+\d+(?:\.\.\d+)?)+)", text).group(1)
    wh = Warehouse(rows, cols, racks=tuple(Rack(c) for c in _cells(storage)))
    robots = []
    for m in re.finditer(r'robot\s+(\d+)\s*\{\s*start\s+(\d+)\s+item\s+(\d+)\s+goal\s+(\d+)'
                         r'(?:\s+token\s+"([^"]*)")?\s*\}', text):
        rid, start, item, goal = map(int, m.groups()[:4])
        robots.append(Robot(rid, (Task(start, item, goal),), token=m.group(5)))
    la = re.search(r"lookahead\s+(\d+)\s+(\w+)\s+(\w+)(?:\s+choice\s+(\w+))?", text)
    lookahead = Lookahead(int(la.group(1)), la.group(2), la.group(3),
                          choice=la.group(4) or "smallest") if la else Lookahead()
    return Model(str(path), warehouse=wh, robots=tuple(robots), mutex=(Mutex(),),
                 lookahead=lookahead, host=Host())
