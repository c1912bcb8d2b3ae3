"""Every warehouse spec in specs/ delivers under its own settings.

`lookahead run FILE --json` with no option: the spec's lookahead line alone
(its guard, grow, reading, decomposition) must take every robot to the
delivery, and no step may put two robots in one grid cell (the waiting area
and the delivery hold any number).  A step's state names each robot's cell
(`cell:n` when a cell occurs more than once along its tasks).
"""

from __future__ import annotations

import json

import pytest
from conftest import ROOT, run_cli

from lookahead_dsl import api

SPECS = sorted(p for p in (ROOT / "specs").glob("*.des") if api.load(str(p)).warehouse is not None)
# The 14- and 20-robot fleets are the slowest (about 0.6 s and 1.1 s of the
# whole file's 4 s here); they stay in every run, CI included.
FLEETS = {"warehouse_15x20.des", "warehouse_20.des"}


def test_every_warehouse_spec_is_covered():
    names = {p.name for p in SPECS}
    assert names >= FLEETS and "warehouse_changes.des" in names and len(names) >= 6


@pytest.mark.parametrize("spec", SPECS, ids=[p.stem for p in SPECS])
def test_spec_delivers_under_its_own_settings(spec):
    model = api.load(str(spec))
    out = run_cli("run", str(spec.relative_to(ROOT)), "--json", "--no-timing")
    assert out.returncode == 0, out.stderr + out.stdout[-2000:]
    data = json.loads(out.stdout)
    assert data["outcome"] == "delivered", data.get("reason")
    la = model.lookahead
    assert data["settings"]["guard"] == la.guard and data["settings"]["lookahead"] == la.n
    assert data["events_fired"] == len(data["steps"]) and data["steps"], spec.name
    wh = model.warehouse
    exempt = {wh.waiting, wh.delivery_cell}
    for i, step in enumerate(data["steps"]):
        cells = [int(str(c).split(":")[0]) for c in step["state"]]
        grid = [c for c in cells if c not in exempt]
        assert len(grid) == len(set(grid)), f"{spec.name} step {i}: two robots in one cell {step['state']}"
    final = [int(str(c).split(":")[0]) for c in data["final_state"]]
    assert set(final) == {wh.delivery_cell}
