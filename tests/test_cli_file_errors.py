"""run --trace and serve --log/--resume report file problems as diagnostics."""

from conftest import ROOT, run_cli

SPEC = ROOT / "specs" / "paper_case_study.des"


def _blocker(tmp_path):
    f = tmp_path / "f"
    f.write_text("")
    return f  # a plain file where a folder is expected


def test_run_trace_into_a_file_path_is_E901(tmp_path):
    done = run_cli("run", SPEC, "--trace", _blocker(tmp_path) / "t.json")
    assert done.returncode == 1 and "error[E901]" in done.stderr and "Traceback" not in done.stderr


def test_serve_log_into_a_file_path_is_E901(tmp_path):
    done = run_cli("serve", SPEC, "--port", "0", "--log", _blocker(tmp_path) / "x.jsonl", timeout=60)
    assert done.returncode == 1 and "error[E901]" in done.stderr and "Traceback" not in done.stderr


def test_serve_resume_from_a_missing_log_is_E853(tmp_path):
    done = run_cli("serve", SPEC, "--port", "0", "--resume", tmp_path / "missing.jsonl", timeout=60)
    assert done.returncode == 1 and "error[E853]" in done.stderr and "Traceback" not in done.stderr


def test_a_very_long_line_is_shown_as_a_window_around_the_error(tmp_path):
    spec = tmp_path / "long.des"
    spec.write_text("# " + "x" * 5000 + "\nrobot 1 { start 7 item 32 goal 70 }  " + " " * 3000 + "@\n")
    done = run_cli("check", spec)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    excerpt = [l for l in done.stderr.splitlines() if l.startswith("   2 | ")][0]
    caret = done.stderr.splitlines()[done.stderr.splitlines().index(excerpt) + 1]
    assert len(excerpt) < 200
    assert excerpt[caret.index("^")] == "@"
