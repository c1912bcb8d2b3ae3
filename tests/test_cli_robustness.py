"""Bad input the way users give it, to every sub-command: never a traceback.

The contract (docs/design.md, the command line's promises): a bad file gets ``file:line:col:
error[CODE]: message`` (or ``error[CODE]: message`` naming the file when
there is no position) and exit 1; bad usage gets argparse's message (or
``lookahead CMD: error: ...``) and exit 2.  Most cases run in-process
(``cli.main``) so the suite stays fast; one subprocess per sub-command checks
that a real run prints no traceback either.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
from pathlib import Path

import pytest
from conftest import ROOT, run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lookahead_dsl.cli import main, parser

SPEC = ROOT / "specs" / "paper_case_study.des"
FACTORY = ROOT / "specs" / "small_factory.des"
MACH1 = ROOT / "tests" / "cases" / "ads" / "MACH1.ADS"
MOVINGAI = ROOT / "benchmarks" / "data"
DIAGNOSTIC = re.compile(r"^(?:\S+:\d+:\d+: )?error\[E\d{3}\]: ", re.M)
CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")
USAGE = re.compile(r"^lookahead( \w+)*: error: ", re.M)


def _commands() -> set[str]:
    sub = next(a for a in parser()._actions if isinstance(a, argparse._SubParsersAction))
    return set(sub.choices)


COMMANDS = _commands()


def invoke(*args) -> tuple[int, str, str]:
    """``lookahead ARGS`` in-process: (exit code, stdout, stderr)."""
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:  # argparse
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def expect_diagnostic(result, name: str, code: str | None = None) -> None:
    status, _, err = result
    assert "Traceback" not in err
    assert status == 1, err
    assert not CONTROL.search(err), f"control characters reach the terminal: {err!r}"
    assert DIAGNOSTIC.search(err), err
    assert name in err, f"the message does not name {name}:\n{err}"
    if code:
        assert f"error[{code}]" in err, err


def expect_usage(result, words: str = "") -> None:
    status, _, err = result
    assert "Traceback" not in err
    assert status == 2, err
    assert USAGE.search(err), err
    assert words in err, err


def needs(command: str) -> None:
    assert command in COMMANDS, f"`lookahead {command}` is missing from the command line"


# --- bad spec files, to every command that reads one ------------------------


def _argv(command: str, spec: Path, tmp: Path) -> list:
    return {
        "check": ["check", spec],
        "fmt": ["fmt", spec],
        "build": ["build", spec, "-o", tmp / "out"],
        "synth": ["synth", spec],
        "render": ["render", spec, "--grid", "-o", tmp / "grid.svg"],
        "firmware": ["firmware", spec, "-o", tmp / "fw"],
        "run": ["run", spec, "--steps", "1"],
        "serve": ["serve", spec, "--port", "0"],
        "sweep": ["sweep", spec, "--workers", "1", "-o", tmp / "out"],
    }[command]


SPEC_COMMANDS = ["check", "fmt", "build", "synth", "render", "firmware", "run", "serve", "sweep"]

# name -> (file contents or None for "does not exist" or "dir" for a folder, code, position)
BAD_FILES = {
    "missing.des": (None, "E101", False),
    "folder.des": ("dir", "E101", False),
    "binary.des": (bytes(range(256)) * 4, "E101", True),
    "latin1.des": ("robot 1 { start 7 }  # caf\xe9\n".encode("latin-1"), "E101", True),
    "controls.des": (b"warehouse {\x00\x01\x1b[2J }\n", "E002", True),
    "errors.des": (
        b"warehouse { grid 7 x 10  storage 32 }\nrobot 1 { start 7  item 32  goal 99 }\n"
        b"robot 2 { start 4  item 33  goal 64 }\nlookahead 0\n",
        "E301",
        True,
    ),
    "syntax.des": (b"robot 1 { start 7 \n", "E003", True),
}


def _make(tmp: Path, name: str) -> Path:
    path = tmp / name
    content = BAD_FILES[name][0]
    if content == "dir":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    return path


@pytest.mark.parametrize("command", [c for c in SPEC_COMMANDS if c != "serve"])
@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_spec_file(command, name, tmp_path):
    needs(command)
    spec = _make(tmp_path, name)
    _, code, positioned = BAD_FILES[name]
    result = invoke(*_argv(command, spec, tmp_path))
    if command == "fmt" and name == "errors.des":  # fmt lays out what parses, meaning aside
        assert result[0] == 0 and result[1] == spec.read_text(), result[2]
        return
    expect_diagnostic(result, str(spec), code)
    if positioned:
        assert re.search(rf"^{re.escape(str(spec))}:\d+:\d+: error\[{code}\]", result[2], re.M), result[2]
        assert "|" in result[2] and "^" in result[2], "no source line and caret"
    assert not (tmp_path / "out").exists() and not (tmp_path / "fw").exists()


def test_every_semantic_error_is_reported_at_once(tmp_path):
    spec = _make(tmp_path, "errors.des")
    status, _, err = invoke("check", spec)
    assert status == 1
    assert {"E302", "E301", "E401"} <= set(re.findall(r"error\[(E\d{3})\]", err)), err
    assert err.rstrip().endswith("3 errors, 1 warning")


# An empty file is a valid, empty spec: what each command makes of it.
EMPTY_EXIT = {"check": 0, "fmt": 0, "build": 0, "synth": 0, "render": 2, "firmware": 1, "run": 2, "sweep": 2}


@pytest.mark.parametrize("command", sorted(EMPTY_EXIT))
def test_empty_spec(command, tmp_path):
    needs(command)
    spec = tmp_path / "empty.des"
    spec.write_text("")
    status, _, err = invoke(*_argv(command, spec, tmp_path))
    assert "Traceback" not in err
    assert status == EMPTY_EXIT[command], err
    if status:
        assert DIAGNOSTIC.search(err) or USAGE.search(err), err


@pytest.mark.parametrize("command", sorted(COMMANDS - {"tct", "import"}))  # import: test_movingai.py
def test_a_real_process_prints_no_traceback(command, tmp_path):
    spec = _make(tmp_path, "binary.des")
    done = run_cli(*_argv(command, spec, tmp_path), timeout=60)
    assert "Traceback" not in done.stderr
    assert done.returncode == 1 and "error[E101]" in done.stderr, done.stderr


# --- ADS files wrong in each section -----------------------------------------

BAD_ADS = {
    "name": ("M\nN\nState size:\n1\n", "E907", 2),
    "size-missing": ("M\nMarker states:\n0\n", "E902", 3),
    "size-word": ("M\nState size:\nthree\n", "E904", 3),
    "size-negative": ("M\nState size:\n-2\n", "E902", 3),
    "size-huge": ("M\nState size:\n99999999999999\n", "E902", 3),
    "size-twice": ("M\nState size:\n2\n3\n", "E902", 4),
    "marker-word": ("M\nState size:\n2\nMarker states:\nfirst\n", "E904", 5),
    "marker-range": ("M\nState size:\n2\nMarker states:\n2\n", "E903", 5),
    "vocal-short": ("M\nState size:\n2\nVocal states:\n0\n", "E904", 5),
    "trans-short": ("M\nState size:\n2\nTransitions:\n0 11\n", "E904", 5),
    "trans-state": ("M\nState size:\n2\nTransitions:\n0 11 7\n", "E903", 5),
    "trans-label": ("M\nState size:\n2\nTransitions:\n0 12345 1\n", "E906", 5),
    "trans-nondet": ("M\nState size:\n2\nTransitions:\n0 11 1\n0 11 0\n", "E905", 6),
    "trans-digits": ("M\nState size:\n2\nTransitions:\n0 1\u0661 1\n", "E904", 5),
}
TCT_READERS = [
    ["info", "{bad}"],
    ["trim", "{out}", "{bad}"],
    ["sync", "{out}", "{good}", "{bad}"],
    ["meet", "{out}", "{bad}", "{good}"],
    ["isomorph", "{good}", "{bad}"],
    ["supcon", "{out}", "{good}", "{bad}"],
    ["nonconflict", "{bad}", "{good}"],
    ["dot", "{tmp}/OUT.dot", "{bad}"],
    ["condat", "{tmp}/OUT.TXT", "{good}", "{bad}"],
    ["selfloop", "{out}", "{bad}", "11"],
    ["allevents", "{out}", "{bad}"],
    ["project", "{out}", "{bad}", "11"],
    ["minstate", "{out}", "{bad}"],
    ["complement", "{out}", "{bad}", "11"],
    ["supnorm", "{out}", "{good}", "{bad}", "11"],
    ["supreduce", "{out}", "{good}", "{bad}", "{tmp}/D.TXT"],
    ["natobs", "{out}", "{tmp}/EXT.ADS", "{bad}", "11"],
]


@pytest.mark.parametrize("case", sorted(BAD_ADS))
def test_bad_ads_section(case, tmp_path):
    text, code, line = BAD_ADS[case]
    bad = tmp_path / "BAD.ADS"
    bad.write_text(text, encoding="utf-8")
    status, _, err = invoke("tct", "info", bad)
    expect_diagnostic((status, "", err), f"{bad}:{line}:", code)


@pytest.mark.parametrize("argv", TCT_READERS, ids=[a[0] for a in TCT_READERS])
@pytest.mark.parametrize("bad", ["missing", "folder", "binary"])
@pytest.mark.parametrize("suffix", [".ADS", ".gen"])
def test_every_tct_procedure_reports_a_bad_input(argv, bad, suffix, tmp_path):
    path = tmp_path / f"BAD{suffix}"
    if bad == "folder":
        path.mkdir()
    elif bad == "binary":
        path.write_bytes(bytes(range(256)) * 4)
    out = tmp_path / "OUT.ADS"
    args = [a.format(bad=path, good=MACH1, out=out, tmp=tmp_path) for a in argv]
    expect_diagnostic(invoke("tct", *args), str(path), "E901" if bad != "binary" else None)
    assert not out.exists()


# --- output that cannot be written -------------------------------------------


def _blocked(tmp: Path) -> Path:
    """A path under a regular file: no one, root included, can write there."""
    (tmp / "plain").write_text("")
    return tmp / "plain" / "sub"


OUTPUT_CASES = {
    "build": lambda out: ["build", FACTORY, "-o", out],
    "render-automaton": lambda out: ["render", FACTORY, "MACH1", "-o", out / "m.svg"],
    "render-grid": lambda out: ["render", SPEC, "--grid", "-o", out / "g.svg"],
    "render-replay": lambda out: ["render", SPEC, "--replay", "-o", out / "r.html"],
    "firmware": lambda out: ["firmware", SPEC, "-o", out],
    "tct-sync": lambda out: ["tct", "sync", out / "S.ADS", MACH1, MACH1],
    "tct-dot": lambda out: ["tct", "dot", out / "S.dot", MACH1],
    "tct-condat": lambda out: ["tct", "condat", out / "C.TXT", MACH1, MACH1],
    "tct-selfloop": lambda out: ["tct", "selfloop", out / "S.ADS", MACH1, "11"],
    "import": lambda out: [
        "import",
        "movingai",
        MOVINGAI / "warehouse-10-20-10-2-1.map",
        MOVINGAI / "warehouse-10-20-10-2-1-random-1.scen",
        "--robots",
        "2",
        "-o",
        out / "w.des",
    ],
}


@pytest.mark.parametrize("case", sorted(OUTPUT_CASES))
def test_unwritable_output(case, tmp_path):
    out = _blocked(tmp_path)
    expect_diagnostic(invoke(*OUTPUT_CASES[case](out)), str(out), "E901")


def test_render_into_a_missing_folder(tmp_path):
    out = tmp_path / "no" / "such" / "m.svg"
    expect_diagnostic(invoke("render", FACTORY, "MACH1", "-o", out), str(out), "E901")


def test_build_and_firmware_create_missing_folders(tmp_path):
    assert invoke("build", FACTORY, "-o", tmp_path / "a" / "b")[0] == 0
    assert (tmp_path / "a" / "b" / "SUPER.ADS").is_file()
    assert invoke("firmware", SPEC, "-o", tmp_path / "c" / "d")[0] == 0
    assert (tmp_path / "c" / "d" / "robot1" / "main.py").is_file()


# --- bad usage ----------------------------------------------------------------

USAGE_CASES = {
    "no-command": ([], ""),
    "unknown-command": (["frobnicate"], "invalid choice"),
    "check-no-file": (["check"], "required"),
    "build-format": (["build", FACTORY, "-o", "{tmp}", "--format", "xml"], "unknown format xml"),
    "build-format-empty": (["build", FACTORY, "-o", "{tmp}", "--format", ","], "unknown format"),
    "build-budget-negative": (["build", SPEC, "-o", "{tmp}", "--budget", "-5"], "at least 1"),
    "build-budget-zero": (["build", SPEC, "-o", "{tmp}", "--budget", "0"], "at least 1"),
    "build-budget-word": (["build", SPEC, "-o", "{tmp}", "--budget", "lots"], "not a number"),
    "build-no-output": (["build", SPEC], "-o"),
    "synth-budget": (["synth", SPEC, "--budget=-1"], "at least 1"),
    "fmt-both-modes": (["fmt", FACTORY, "--write", "--check"], "not allowed"),
    "render-extension": (["render", FACTORY, "MACH1", "-o", "{tmp}/m.gif"], "picture format"),
    "render-no-extension": (["render", FACTORY, "MACH1", "-o", "{tmp}/m"], "picture format"),
    "render-unknown-name": (["render", FACTORY, "MAHC1", "-o", "{tmp}/m.svg"], "did you mean MACH1"),
    "render-unknown-robot": (["render", SPEC, "ROBOT9", "-o", "{tmp}/m.svg"], "ROBOT9"),
    "render-nothing": (["render", FACTORY, "-o", "{tmp}/m.svg"], "required"),
    "render-grid-without-warehouse": (["render", FACTORY, "--grid", "-o", "{tmp}/g.svg"], "no warehouse"),
    "render-robots-word": (["render", SPEC, "--grid", "--robots", "all", "-o", "{tmp}/g.svg"], "--robots"),
    "render-robots-unknown": (["render", SPEC, "--grid", "--robots", "7", "-o", "{tmp}/g.svg"], "no robot 7"),
    "render-max-states": (["render", SPEC, "ROBOT1", "--max-states", "0", "-o", "{tmp}/m.svg"], "at least 1"),
    "render-labels-word": (["render", FACTORY, "MACH1", "--labels", "cells", "-o", "{tmp}/m.svg"], "invalid choice"),
    "render-labels-grid": (["render", SPEC, "--grid", "--labels", "number", "-o", "{tmp}/g.svg"], "NAME"),
    "render-layout-replay": (["render", SPEC, "--replay", "--layout", "top-bottom", "-o", "{tmp}/r.svg"], "NAME"),
    "firmware-port": (["firmware", SPEC, "-o", "{tmp}", "--port", "0"], "1..65535"),
    "firmware-host-empty": (["firmware", SPEC, "-o", "{tmp}", "--host", ""], "not a host address"),
    "firmware-host-space": (["firmware", SPEC, "-o", "{tmp}", "--host", "my host"], "not a host address"),
    "firmware-transport": (["firmware", SPEC, "-o", "{tmp}", "--transport", "pigeon"], "invalid choice"),
    "tct-nothing": (["tct"], ""),
    "tct-unknown": (["tct", "supremum"], "invalid choice"),
    "tct-inputs": (["tct", "supcon", "{tmp}/S.ADS", MACH1], "required"),
    "tct-selfloop-event": (["tct", "selfloop", "{tmp}/S.ADS", MACH1, "start"], "invalid int"),
    "tct-budget": (["tct", "sync", "{tmp}/S.ADS", MACH1, "--budget", "0"], "at least 1"),
    "run-lookahead-zero": (["run", SPEC, "--lookahead", "0"], "--lookahead"),
    "run-lookahead-negative": (["run", SPEC, "--lookahead=-2"], "--lookahead"),
    "run-steps-negative": (["run", SPEC, "--steps=-1"], "--steps"),
    "run-at-count": (["run", SPEC, "--at", "7,4"], "--at"),
    "run-at-word": (["run", SPEC, "--at", "x,y,z"], "--at"),
    "run-at-cell": (["run", SPEC, "--at", "999,4,1"], "--at"),
    "run-at-occurrence": (["run", SPEC, "--at", "7:9,4,1"], "--at"),
    "run-attitude": (["run", SPEC, "--attitude", "hopeful"], "invalid choice"),
}


@pytest.mark.parametrize("case", sorted(USAGE_CASES))
def test_bad_usage(case, tmp_path):
    argv, words = USAGE_CASES[case]
    if argv and case != "unknown-command":
        needs(argv[0])
    status, _, err = result = invoke(*[str(a).format(tmp=tmp_path) for a in argv])
    if case in ("no-command", "tct-nothing"):
        assert status == 2 and "usage:" in err and "Traceback" not in err
        return
    expect_usage(result, words)


def test_every_tct_procedure_has_cases():
    from lookahead_dsl.cli.tct import PROCEDURES

    assert set(PROCEDURES) == {argv[0] for argv in TCT_READERS}


# --- MovingAI files, to `lookahead import movingai` ---------------------------

MAP = MOVINGAI / "warehouse-10-20-10-2-1.map"
SCEN = MOVINGAI / "warehouse-10-20-10-2-1-random-1.scen"
# name -> (contents or None for "does not exist" or "dir" for a folder, code as map, as scen, positioned)
BAD_MOVINGAI = {
    "missing": (None, "E940", "E940", False),
    "folder": ("dir", "E940", "E940", False),
    "binary": (bytes(range(256)) * 4, "E940", "E940", True),
    "latin1": ("type octile caf\xe9\n".encode("latin-1"), "E940", "E940", True),
    "controls": (b"type octile\nheight 1\nwidth 3\nmap\n\x00\x1b[\n", "E942", "E943", True),
    "scen-fields": (b"version 1\n0\tm.map\t161\x1b[2J\n", "E941", "E944", True),
}


@pytest.mark.parametrize("which", ["map", "scen"])
@pytest.mark.parametrize("name", sorted(BAD_MOVINGAI))
def test_bad_movingai_file(which, name, tmp_path):
    needs("import")
    content, as_map, as_scen, positioned = BAD_MOVINGAI[name]
    path = tmp_path / f"{name}.{which}"
    if content == "dir":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    files = [path, SCEN] if which == "map" else [MAP, path]
    code = as_map if which == "map" else as_scen
    result = invoke("import", "movingai", *files, "-o", tmp_path / "out.des")
    expect_diagnostic(result, str(path), code)
    if positioned:
        assert re.search(rf"^{re.escape(str(path))}:\d+:\d+: error\[{code}\]", result[2], re.M), result[2]
        assert "|" in result[2] and "^" in result[2], "no source line and caret"
    assert not (tmp_path / "out.des").exists()


def test_import_in_a_real_process_prints_no_traceback(tmp_path):
    binary = tmp_path / "binary.map"
    binary.write_bytes(bytes(range(256)) * 4)
    done = run_cli("import", "movingai", binary, SCEN, timeout=60)
    assert "Traceback" not in done.stderr
    assert done.returncode == 1 and "error[E940]" in done.stderr, done.stderr


def test_every_command_has_cases():
    covered = {c for c in SPEC_COMMANDS} | {"tct", "import"}
    assert covered >= COMMANDS, f"sub-commands without robustness cases: {sorted(COMMANDS - covered)}"


# A state map beside an ADS file that does not fit it is ignored, whatever it holds.
BAD_STATE_MAPS = {
    "not-json": "nonsense",
    "a-list": "[1, 2]",
    "too-few-states": '{"states": {"0": 1}}',
    "infinite-event": '{"states": {"0": 1, "1": 2, "2": 3}, "events": {"11": {"original": 1e400, '
    '"controllable": true}}}',
    "word-event": '{"states": {"0": 1, "1": 2, "2": 3}, "events": {"11": {"original": "x"}}}',
    "deep": '{"states": ' + "[" * 100_000 + "]" * 100_000 + "}",
}


@pytest.mark.parametrize("case", sorted(BAD_STATE_MAPS))
def test_a_state_map_that_does_not_fit_is_ignored(case, tmp_path):
    shutil.copy(MACH1, tmp_path / "MACH1.ADS")
    (tmp_path / "MACH1.json").write_text(BAD_STATE_MAPS[case], encoding="utf-8")
    status, out, err = invoke("tct", "info", tmp_path / "MACH1.ADS", "--json")
    assert status == 0 and "Traceback" not in err, err
    assert json.loads(out)["states"] == 3


# --- ADS files broken line by line --------------------------------------------

ADS_WORDS = [
    "*",
    "0",
    "1",
    "-1",
    "9999",
    "10000",
    "2000001",
    "+3",
    "1.5",
    "x",
    ",",
    "(",
    ")",
    "[ ]",
    "\t",
    "",
    "\x00",
    "é",
    "State size:",
    "Marker states:",
    "Vocal states:",
    "Transitions:",
    "MARKER STATES",
    "# note",
]


@st.composite
def broken_ads(draw) -> str:
    lines = (
        draw(st.sampled_from([MACH1, ROOT / "tests" / "cases" / "warehouse" / "ROBOT1.ADS"]))
        .read_text(encoding="utf-8")
        .splitlines()
    )
    for _ in range(draw(st.integers(1, 5))):
        at = draw(st.integers(0, len(lines)))
        op = draw(st.sampled_from(["delete", "insert", "replace"]))
        if op == "insert" or not lines:
            lines.insert(at, draw(st.sampled_from(ADS_WORDS)))
            continue
        at = min(at, len(lines) - 1)
        if op == "delete":
            del lines[at]
        else:
            words = lines[at].split() or [""]
            words[draw(st.integers(0, len(words) - 1))] = draw(st.sampled_from(ADS_WORDS))
            lines[at] = " ".join(words)
    return "\n".join(lines)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(broken_ads())
def test_a_broken_ads_file_gives_an_automaton_or_diagnostics_inside_it(text):
    from lookahead_dsl.api import ads_text, parse_ads, trim
    from lookahead_dsl.diagnostics import DiagnosticError

    try:
        g = parse_ads(text, "x.ADS")
    except DiagnosticError as exc:
        lines = max(1, len(text.splitlines()))
        assert all(d.span is not None and 1 <= d.span.line <= lines for d in exc.diagnostics)
        return
    assert parse_ads(ads_text(g), "y.ADS").num_states == g.num_states
    trim(g)


def test_a_byte_order_mark_is_not_part_of_the_text(tmp_path):
    spec = tmp_path / "bom.des"
    spec.write_bytes(b"\xef\xbb\xbf" + FACTORY.read_bytes())
    assert invoke("check", spec)[0] == 0
    assert invoke("fmt", "--check", spec)[0] == 0
    bad = tmp_path / "bad.des"
    bad.write_bytes(b"\xef\xbb\xbfrobot 1 { start 7 }\xff\n")
    status, _, err = invoke("check", bad)
    assert status == 1 and f"{bad}:1:20: error[E101]" in err and "(byte 0xff)" in err, err
    assert "   1 | robot 1 { start 7 }\ufffd\n     |                    ^\n" in err, err


@pytest.mark.parametrize(
    "argv", [["tct", "info", MACH1], ["fmt", FACTORY], ["check", FACTORY]], ids=["tct-info", "fmt", "check"]
)
def test_a_reader_that_goes_away_is_no_error(argv):
    """``lookahead ... | head -1``: the pipe closes before the output is written."""
    import os
    import subprocess
    import sys

    read, write = os.pipe()
    os.close(read)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    try:
        done = subprocess.run(
            [sys.executable, "-m", "lookahead_dsl", *map(str, argv)],
            stdout=write,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
            timeout=60,
        )
    finally:
        os.close(write)
    assert done.returncode == 0 and done.stderr == "", done.stderr


def test_build_writes_ads_that_reads_back_whatever_the_labels(tmp_path):
    spec = tmp_path / "labels.des"
    spec.write_text(
        "automaton A { events { 9999 a  9998 b controllable  20000 c } states x y initial x\n"
        "  marked x  x -9998-> y  y -9999-> x  y -20000-> y }\n",
        encoding="utf-8",
    )
    status, _, err = invoke("build", spec, "-o", tmp_path / "out")
    assert status == 0 and "warning[W901]" in err, err
    status, out, err = invoke("tct", "info", tmp_path / "out" / "A.ADS", "--json")
    assert status == 0, err
    assert json.loads(out)["events"] == [9998, 9999, 20000]  # the state map restores the labels


@pytest.mark.parametrize("trace", ["missing", "folder", "binary", "not-a-trace"])
def test_replay_of_a_bad_trace(trace, tmp_path):
    path = tmp_path / "trace.json"
    if trace == "folder":
        path.mkdir()
    elif trace == "binary":
        path.write_bytes(bytes(range(256)))
    elif trace == "not-a-trace":
        path.write_text('{"steps": 5}', encoding="utf-8")
    status, _, err = invoke("render", SPEC, "--replay", path, "-o", tmp_path / "replay.svg")
    assert "Traceback" not in err
    assert status in (1, 2) and (DIAGNOSTIC.search(err) or USAGE.search(err)), err
    assert str(path) in err, err
