"""The specs the host tests serve, as models, when ``api.load`` is not available yet."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from firmware_support import case_study_model
from lookahead_dsl.semantics.model import Host, Mutex


def fallback_model(path: str):
    """The model of ``path`` (only the case study is known without the parser)."""
    name = Path(path).name
    if name == "paper_case_study.des":
        return replace(case_study_model(path), mutex=(Mutex(),), host=Host())
    if name == "host_tokens.des":
        m = replace(case_study_model(path), mutex=(Mutex(),), host=Host())
        tokens = {1: "r1-7f3a", 2: "r2-c41d", 3: "r3-09be"}
        return replace(m, robots=tuple(replace(r, token=tokens[r.id]) for r in m.robots))
    raise SystemExit(f"no parser in this tree for {path}")
