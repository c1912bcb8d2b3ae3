"""The blocking answers in the spec: `grow M` and `guard off|filter|rescue` on the
lookahead line reach the model, `lookahead fmt`, `Settings.of`, `lookahead run`
(whose options override them) and the host (whose default is the spec's)."""

from __future__ import annotations

import json

import pytest
from conftest import ROOT, run_cli

from lookahead_dsl import api
from lookahead_dsl.host.fleet import Fleet, serve_guard
from lookahead_dsl.online.settings import Settings

CASE = (ROOT / "specs" / "paper_case_study.des").read_text(encoding="utf-8")
LINE = "lookahead 3 optimistic window        # N, attitude, reading"


def _case(lookahead: str):
    assert LINE in CASE
    return api.load_text(CASE.replace(LINE, lookahead), "case.des")


def test_grow_and_guard_reach_the_model_and_the_settings():
    m = _case("lookahead 3 optimistic window grow 5 guard filter")
    assert (m.lookahead.grow, m.lookahead.guard) == (5, "filter")
    s = Settings.of(m.lookahead)
    assert (s.n, s.grow, s.guard) == (3, 5, "filter")
    assert Settings.of(m.lookahead, guard="rescue", grow=None).guard == "rescue"
    plain = _case("lookahead 3")
    assert (plain.lookahead.grow, plain.lookahead.guard) == (0, "off")


def test_options_may_come_in_any_order_and_format_unchanged():
    text = CASE.replace(LINE, "lookahead 2  guard   rescue grow 4 horizon")
    m = api.load_text(text, "case.des")
    assert (m.lookahead.n, m.lookahead.guard, m.lookahead.grow, m.lookahead.reading) == (2, "rescue", 4, "horizon")
    once = api.format_text(text)
    assert "lookahead 2 guard rescue grow 4 horizon\n" in once
    assert api.format_text(once) == once
    assert api.load_text(once, "case.des").lookahead == m.lookahead


def test_the_spec_guard_decides_the_largest_label_run_and_the_cli_overrides_it(tmp_path):
    spec = tmp_path / "largest.des"
    spec.write_text(CASE.replace(LINE, "lookahead 3 choice largest guard rescue"), encoding="utf-8")
    rescued = run_cli("run", str(spec), "--json", "--no-timing")
    assert rescued.returncode == 0, rescued.stderr
    data = json.loads(rescued.stdout)
    assert data["outcome"] == "delivered" and data["settings"]["guard"] == "rescue"
    bare = run_cli("run", str(spec), "--json", "--no-timing", "--guard", "off")
    assert bare.returncode == 1 and json.loads(bare.stdout)["events_fired"] == 6


def test_spec_grow_gets_past_a_halt():
    # The largest-label policy halts after 6 events at N = 3; a grown lookahead moves on.
    halted = api.run(_case("lookahead 3 choice largest"))
    grown = api.run(_case("lookahead 3 choice largest grow 6"))
    assert halted.outcome == "blocked" and halted.events_fired == 6
    assert grown.events_fired > 6
    assert any(s.get("note", "").startswith("lookahead grown") for s in grown.to_json()["steps"])


@pytest.mark.parametrize(
    "line,guard",
    [
        ("lookahead 3", "rescue"),  # the spec says nothing: the host's own default
        ("lookahead 3 guard off", "off"),  # an explicit guard is kept, even `off`
        ("lookahead 3 guard filter", "filter"),
    ],
)
def test_the_host_uses_the_spec_guard(line, guard):
    m = _case(line)
    assert serve_guard(m.lookahead) == guard
    assert Fleet(m).sup.settings.guard == guard
    assert Fleet(m, guard="off").sup.settings.guard == "off"  # --guard overrides
