"""The parser is reentrant (each parse collects its own comments) and lark's
tables are cached in a private folder: a parser loaded from the cache gives
the same trees, tokens and diagnostics as one built from the grammar."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading

from conftest import ROOT

from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.syntax import parse
from lookahead_dsl.syntax.grammar import collecting_comments, grammar_cache, grammar_text

SPEC = "# one\nevents { north 1 }  # two\n# three\nrobot 1 { start 7 item 32 goal 70 }\n"


def _comments(text: str) -> list[str]:
    return [str(c) for c in parse(text, "t.des").comments]


def test_a_parse_inside_another_keeps_its_comments_apart():
    with collecting_comments() as outer:
        inner = _comments(SPEC)
        assert outer.comments == []  # nothing of the inner parse leaks out
    assert inner == ["# one", "# two", "# three"]


def test_parses_in_threads_keep_their_comments_apart():
    texts = {n: "".join(f"# c{n}.{i}\n" for i in range(n)) + "events { north 1 }\n" for n in range(1, 9)}
    wrong: list[str] = []
    start = threading.Barrier(len(texts))

    def work(n: int) -> None:
        start.wait()
        for _ in range(20):
            got = _comments(texts[n])
            if got != [f"# c{n}.{i}" for i in range(n)]:
                wrong.append(f"{n}: {got}")

    threads = [threading.Thread(target=work, args=(n,)) for n in texts]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert wrong == []


def test_the_comment_limit_belongs_to_its_parse():
    text = "".join(f"# {i}\n" for i in range(50)) + "events { north 1 }\n"
    try:
        parse(text, "t.des", max_tokens=10)
    except DiagnosticError as exc:
        assert [d.code for d in exc.diagnostics] == ["E007"]
    else:
        raise AssertionError("50 comments passed a limit of 10 tokens")
    assert len(_comments(text)) == 50  # the next parse starts with no limit of the last one


_CHILD = """
import json, sys
from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.syntax import parse, tokens
from lookahead_dsl.syntax.grammar import lark_parser
out = {}
for path in sys.argv[1:]:
    text = open(path, encoding="utf-8").read()
    tree = parse(text, path)
    out[path] = [repr(tree.statements), [str(c) for c in tree.comments],
                 [(t.type, str(t), t.line, t.column) for t in tokens(text, path)]]
for bad in ("robot { start 1 }", "warehouse { grid 7 10 }", "events { north 1 ", "robott 1 {}"):
    try:
        parse(bad, "bad.des")
    except DiagnosticError as exc:
        out[bad] = [d.render(bad) for d in exc.diagnostics]
out["rules"] = len(lark_parser().rules)
print(json.dumps(out))
"""


def _child(cache_home, *, cache: str = "on") -> dict:
    env = dict(os.environ, XDG_CACHE_HOME=str(cache_home), LOOKAHEAD_CACHE=cache)
    specs = [str(p) for p in sorted((ROOT / "specs").glob("*.des"))[:6]]
    done = subprocess.run(
        [sys.executable, "-c", _CHILD, *specs], capture_output=True, text=True, env=env, cwd=ROOT, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_a_cached_parser_parses_as_a_built_one(tmp_path):
    built = _child(tmp_path, cache="off")
    assert not (tmp_path / "lookahead-dsl").exists()
    first = _child(tmp_path)  # builds and writes the cache
    folder = tmp_path / "lookahead-dsl"
    files = list(folder.iterdir())
    assert len(files) == 1 and files[0].name.startswith("des-"), files
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700
    loaded = _child(tmp_path)  # reads it
    assert built == first == loaded
    assert built["rules"] > 50 and len(built) > 6


def test_no_cache_in_a_folder_others_may_write(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("LOOKAHEAD_CACHE", raising=False)
    own = grammar_cache(grammar_text())
    folder = tmp_path / "lookahead-dsl"
    assert own is not None and own.parent == folder
    folder.chmod(0o777)  # lark's cache is a pickle: loading another's runs their code
    assert grammar_cache(grammar_text()) is None
    folder.chmod(0o700)
    monkeypatch.setenv("LOOKAHEAD_CACHE", "off")
    assert grammar_cache(grammar_text()) is None
    monkeypatch.delenv("LOOKAHEAD_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")  # never a cache in the working folder
    assert grammar_cache(grammar_text()) is None


def test_a_damaged_cache_file_is_rebuilt(tmp_path):
    built = _child(tmp_path, cache="off")
    _child(tmp_path)
    (cached,) = (tmp_path / "lookahead-dsl").iterdir()
    cached.write_bytes(cached.read_bytes()[:200])
    assert _child(tmp_path) == built
    assert _child(tmp_path) == built


# Specs with a syntax error each: an expected-word list (which must name the
# `local` reading), a missing robot number, a missing `x`, a block left open,
# a misspelt statement, a character the language does not have.
BAD_SPECS = {
    "reading.des": "robot 1 { start 7 goal 70 }\nlookahead 3 lokal\n",
    "robot.des": "robot { start 1 }\n",
    "grid.des": "warehouse { grid 7 10 }\n",
    "open.des": "events { north 1 \n",
    "statement.des": "robott 1 {}\n",
    "character.des": "robot 1 { start 7 goal 70 } $\n",
}


def _check(folder, cache_home, cache: str) -> tuple[int, str, str]:
    env = dict(os.environ, XDG_CACHE_HOME=str(cache_home), LOOKAHEAD_CACHE=cache)
    files = [str(folder / name) for name in BAD_SPECS]
    done = subprocess.run(
        [sys.executable, "-m", "lookahead_dsl", "check", *files],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )
    return done.returncode, done.stdout, done.stderr


def test_check_reports_the_same_with_the_cache_on_and_off(tmp_path):
    specs = tmp_path / "specs"
    specs.mkdir()
    for name, text in BAD_SPECS.items():
        (specs / name).write_text(text, encoding="utf-8")
    home = tmp_path / "home"
    off = _check(specs, home, "off")
    assert not (home / "lookahead-dsl").exists()
    written = _check(specs, home, "on")
    (cached,) = (home / "lookahead-dsl").iterdir()
    stamp = cached.stat().st_mtime_ns
    loaded = _check(specs, home, "on")
    assert cached.stat().st_mtime_ns == stamp  # read, not written again
    assert off == written == loaded
    code, _, errors = off
    assert code == 1
    for name in BAD_SPECS:
        assert f"{name}: 1 error" in errors, name
    assert errors.count("error[E00") == len(BAD_SPECS)
    expected = next(line for line in errors.splitlines() if line.startswith(str(specs / "reading.des")))
    assert "expected" in expected and "`local`" in expected
