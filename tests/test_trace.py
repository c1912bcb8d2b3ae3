"""The typed trace (lookahead_dsl/online/trace.py): a run to a Trace, to a
file and back; the builder's snapshots; both file forms read to one Trace;
each state the trace gives equals the run's own."""

from __future__ import annotations

import json
from dataclasses import replace
from typing import NotRequired, TypedDict

import pytest
from conftest import ROOT

from lookahead_dsl import api
from lookahead_dsl.cli import main
from lookahead_dsl.export.trace_read import parse_trace, read_trace
from lookahead_dsl.online.trace import Header, TraceBuilder, trace_text, with_timing

SPEC = ROOT / "specs" / "paper_case_study.des"
CHANGES = ROOT / "specs" / "warehouse_changes.des"


@pytest.fixture(scope="module")
def runs():
    return {name: api.run(api.load(str(path))) for name, path in (("paper", SPEC), ("changes", CHANGES))}


@pytest.mark.parametrize("name", ["paper", "changes"])
@pytest.mark.parametrize("every", [1, 4, 1000])
def test_run_to_trace_to_file_to_trace(runs, name, every, tmp_path):
    run = runs[name]
    trace = run.to_trace("sha256:x", snapshot_every=every)
    assert list(trace.states()) == [(s.robots, s.state) for s in run.steps]
    assert (trace.end.robots, trace.end.cells) == (run.robots, run.final_state)
    assert (trace.events_fired, trace.max_supervisor_states) == (run.events_fired, run.max_supervisor_states)
    assert [e.label for e in trace.events] == [s.fired for s in run.steps]
    assert [e.seconds for e in trace.events] == [s.seconds for s in run.steps]
    path = tmp_path / "run.jsonl"
    path.write_text(trace_text(trace), encoding="utf-8")
    model = api.load(str(SPEC if name == "paper" else CHANGES))
    again = read_trace(str(path), model)
    assert again == with_rounded_seconds(trace)
    assert trace_text(again) == path.read_text(encoding="utf-8")


def with_rounded_seconds(trace):
    return replace(trace, events=tuple(replace(e, seconds=round(e.seconds, 6)) for e in trace.events))


@pytest.mark.parametrize("name", ["paper", "changes"])
def test_the_run_json_and_the_event_trace_read_to_one_trace(runs, name):
    run = runs[name]
    model = api.load(str(SPEC if name == "paper" else CHANGES))
    from_json = parse_trace(json.dumps(run.to_json(timing=False)), "run.json", model)
    from_events = parse_trace(trace_text(run.to_trace(timing=False)), "run.jsonl", model)

    # The run JSON names no robot per event: the reader finds it where one cell changed.
    def unmoved(events):
        return [replace(e, robot=None, source=None, target=None) for e in events]

    assert unmoved(from_json.events) == unmoved(from_events.events)
    found = [(a.robot, b.robot) for a, b in zip(from_json.events, from_events.events) if a.robot is not None]
    assert found and all(a == b for a, b in found)
    assert list(from_json.states()) == list(from_events.states())
    assert from_json.end == from_events.end


def test_the_changes_run_snapshots_where_the_cells_jump(runs):
    run = runs["changes"]
    trace = run.to_trace(snapshot_every=1000)
    jumps = [i for i, s in enumerate(run.steps) if i and (s.robots != run.steps[i - 1].robots)]
    assert jumps, "the spec's changes should add or remove a robot"
    assert {j for j in jumps} <= {s.index for s in trace.snapshots}


def test_the_builder_snapshots_every_k_events_and_keeps_cells_per_robot():
    lines: list[str] = []
    build = TraceBuilder(Header((1, 2), (0, 0), (), "", 3), sink=lines.append, keep=False)
    for k in range(7):
        build.event(10 + k, 1 + k % 2, 100 + k, seconds=0.5, sizes=(2, 3))
    trace = build.end("stopped")
    assert trace.events == ()  # not kept: written to the sink only
    assert [json.loads(x).get("snapshot") for x in lines if x.startswith('{"snapshot"')] == [0, 3, 6]
    assert json.loads(lines[-1]) == {"end": "stopped", "events": 7, "robots": [1, 2], "cells": [106, 105]}
    snap6 = json.loads(next(x for x in lines if '"snapshot": 6' in x))
    assert snap6["cells"] == [104, 105]
    read = parse_trace("".join(lines))
    assert len(read.events) == 7 and read.end.cells == (106, 105)
    assert list(read.states())[6] == ((1, 2), (104, 105))


def test_the_builder_refuses_a_robot_it_does_not_know():
    build = TraceBuilder(Header((1,), (0,)))
    with pytest.raises(ValueError, match="robot 5"):
        build.event(3, 5, 7)


def test_timing_can_be_left_out(runs):
    trace = with_timing(runs["paper"].to_trace(), False)
    assert all(e.seconds is None for e in trace.events)
    assert '"seconds"' not in trace_text(trace)


def test_run_writes_the_event_trace_and_keeps_its_json(tmp_path, capsys):
    events = tmp_path / "run.jsonl"
    assert main(["run", str(SPEC), "--no-timing", "--json", "--events", str(events)]) == 0
    out = capsys.readouterr().out
    golden = (ROOT / "tests" / "cases" / "online" / "paper_smallest.trace.json").read_text(encoding="utf-8")
    assert out == golden
    trace = read_trace(str(events), api.load(str(SPEC)))
    assert trace.header.spec_hash.startswith("sha256:") and len(trace.header.spec_hash) == 71
    assert list(trace.states()) == list(parse_trace(golden).states())


def test_each_record_turns_back_into_what_it_was_written_from():
    """Every field of each record type, set to a value of its own, survives
    the writer and the reader's conversion (a field the one forgets fails)."""
    from dataclasses import fields

    from lookahead_dsl.online import trace as t

    header = t.Header((3, 5), (0, 7), (("choice", "first"), ("depth", 2)), "sha256:ab", 9, 2)
    event = t.Event(4, 31, 5, 7, 8, 2, 0.25, (3, 4), 12, (5, 6), (31, 33), "grown", ("arrive 5",))
    snap = t.Snapshot(4, (3, 5), (1, 7))
    end = t.End("blocked", 4, (3, 5), (1, 8), "deadlock", (3, 5))
    for value, write, read in (
        (header, t.header_json, t.header_of),
        (event, t.event_json, t.event_of),
        (snap, t.snapshot_json, t.snapshot_of),
        (end, t.end_json, t.end_of),
    ):
        assert read(json.loads(json.dumps(write(value)))) == value
        assert all(getattr(value, f.name) != f.default for f in fields(value))  # each field set above


class _Two(TypedDict):
    a: int
    b: NotRequired[int]


def test_the_readers_shapes_name_every_field_of_the_typed_records():
    from lookahead_dsl.export import trace_json, trace_read
    from lookahead_dsl.export.trace_json import record_shape

    for shape in (trace_read.HEADER, trace_read.EVENT, trace_read.SNAPSHOT, trace_read.END):
        assert shape and all(kind in trace_json.WHAT for _, kind in shape.values())
    assert trace_read.EVENT["event"] == (True, "count") and trace_read.EVENT["from"] == (False, "count")
    assert [k for k, (required, _) in trace_read.END.items() if not required] == ["reason", "robots_involved"]

    assert record_shape(_Two, {"b": "count", "a": "count"}) == {"b": (False, "count"), "a": (True, "count")}
    with pytest.raises(TypeError, match="name"):
        record_shape(_Two, {"a": "count"})
