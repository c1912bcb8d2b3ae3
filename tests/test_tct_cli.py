"""``lookahead tct ...`` on the Small Factory, as a user runs it."""

from __future__ import annotations

import json

import pytest
from conftest import run_cli
from small_factory import small_factory, tct_automaton

from lookahead_dsl.automata import condat, isomorph
from lookahead_dsl.formats.ads import read_ads, write_ads


@pytest.fixture(scope="module")
def factory(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sf")
    sf = small_factory()
    for g in (
        sf["MACH1"],
        sf["MACH2"],
        tct_automaton("BUF", 2, [(0, 10, 1), (1, 21, 0)], [0]),
        tct_automaton("BR", 2, [(0, 22, 1), (1, 23, 0), (0, 13, 0)], [0]),
    ):
        write_ads(g, folder / f"{g.name}.ADS", state_map=False)
    return folder


def ok(*args, cwd):
    r = run_cli("tct", *args, cwd=cwd)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    return r.stdout


def test_small_factory_session(factory):
    sf = small_factory()
    assert ok("sync", "FACT.ADS", "MACH1.ADS", "MACH2.ADS", cwd=factory) == "FACT (9,24)\n"
    assert (
        ok("selfloop", "BUFSPEC.ADS", "BUF.ADS", "11", "12", "13", "20", "22", "23", cwd=factory) == "BUFSPEC (2,14)\n"
    )
    assert ok("selfloop", "BRSPEC.ADS", "BR.ADS", "10", "11", "12", "20", "21", cwd=factory) == "BRSPEC (2,13)\n"
    assert ok("meet", "SPEC.ADS", "BUFSPEC.ADS", "BRSPEC.ADS", cwd=factory) == "SPEC (4,22)\n"
    assert ok("supcon", "SUPER.ADS", "FACT.ADS", "SPEC.ADS", cwd=factory) == "SUPER (12,24)\n"
    sup = read_ads(factory / "SUPER.ADS")
    assert isomorph(sup, sf["SUPER"])
    # product states remember where they came from, across files (NAME.json)
    assert json.loads((factory / "SUPER.json").read_text())["states"]["0"] == [[0, 0], [0, 0]]
    ok("condat", "SUPDAT.TXT", "FACT.ADS", "SUPER.ADS", cwd=factory)
    text = (factory / "SUPDAT.TXT").read_text()
    assert "SUPER is CONTROLLABLE" in text
    data = {
        int(l.split(":")[0]): [int(x) for x in l.split(":")[1].split()] for l in text.splitlines() if l[:1].isdigit()
    }
    assert data == condat(read_ads(factory / "FACT.ADS"), sup)
    assert ok("trim", "T.ADS", "SUPER.ADS", cwd=factory) == "T (12,24)\n"


def test_info_json(factory):
    info = json.loads(ok("info", "MACH1.ADS", "--json", cwd=factory))
    assert {k: info[k] for k in ("name", "states", "transitions", "marked", "events")} == {
        "name": "MACH1",
        "states": 3,
        "transitions": 4,
        "marked": 1,
        "events": [10, 11, 12, 13],
    }
    assert "MACH1: 3 states, 4 transitions, 1 marked" in ok("info", "MACH1.ADS", cwd=factory)


def test_yes_no_answers_use_the_exit_code(factory):
    assert ok("isomorph", "MACH1.ADS", "MACH1.ADS", cwd=factory).startswith("MACH1 and MACH1 are isomorphic")
    r = run_cli("tct", "isomorph", "MACH1.ADS", "MACH2.ADS", cwd=factory)
    assert r.returncode == 1 and "not isomorphic" in r.stdout
    assert "nonconflicting" in ok("nonconflict", "MACH1.ADS", "MACH2.ADS", cwd=factory)
    r = run_cli("tct", "nonconflict", "BUF.ADS", "BR.ADS", "--json", cwd=factory)
    assert json.loads(r.stdout) == {"nonconflicting": True} and r.returncode == 0


def test_allevents(factory):
    assert ok("allevents", "ALL.ADS", "MACH1.ADS", cwd=factory) == "ALL (1,4)\n"
    r = run_cli("tct", "selfloop", "X.ADS", "MACH1.ADS", "12000", cwd=factory)
    assert r.returncode == 1 and "error[E906]" in r.stderr


def test_dot(factory):
    ok("dot", "MACH1.dot", "MACH1.ADS", cwd=factory)
    text = (factory / "MACH1.dot").read_text()
    assert text.startswith('digraph "MACH1" {') and "style=dashed" in text


def test_bad_input_is_a_diagnostic_not_a_traceback(factory):
    (factory / "BAD.ADS").write_text("BAD\nState size:\n2\nTransitions:\n0 11 4\n")
    r = run_cli("tct", "supcon", "OUT.ADS", "BAD.ADS", "MACH1.ADS", cwd=factory)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "BAD.ADS:5:6: error[E903]: state 4 out of range (states are 0 to 1)" in r.stderr
    assert "help:" in r.stderr and not (factory / "OUT.ADS").exists()
    r = run_cli("tct", "trim", "OUT.ADS", "MISSING.ADS", cwd=factory)
    assert r.returncode == 1 and "error[E901]" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("tct", "sync", "no/such/dir/OUT.ADS", "MACH1.ADS", cwd=factory)
    assert r.returncode == 1 and "error[E901]: cannot write" in r.stderr


def test_bad_usage_exits_2(factory):
    assert run_cli("tct", cwd=factory).returncode == 2
    assert run_cli("tct", "supcon", "OUT.ADS", "FACT.ADS", cwd=factory).returncode == 2


def test_budget(factory):
    r = run_cli("tct", "sync", "BIG.ADS", "MACH1.ADS", "MACH2.ADS", "--budget", "5", cwd=factory)
    assert r.returncode == 1 and "error[E910]" in r.stderr and "5 states" in r.stderr


def test_project_minstate_complement(factory):
    from lookahead_dsl.automata import complement, minstate, project

    ok("sync", "FACT.ADS", "MACH1.ADS", "MACH2.ADS", cwd=factory)
    fact = read_ads(factory / "FACT.ADS")
    # erase the machines' breakdowns and repairs (TCT asks for the null events)
    assert ok("project", "PFACT.ADS", "FACT.ADS", "12,13,22,23", cwd=factory) == "PFACT (4,12)\n"
    assert isomorph(read_ads(factory / "PFACT.ADS"), project(fact, [12, 13, 22, 23]))
    assert ok("minstate", "MFACT.ADS", "FACT.ADS", cwd=factory) == "MFACT (9,24)\n"
    assert isomorph(read_ads(factory / "MFACT.ADS"), minstate(fact))
    assert ok("complement", "CBUF.ADS", "BUF.ADS", cwd=factory) == "CBUF (3,6)\n"
    assert ok("complement", "CBUF2.ADS", "BUF.ADS", "11, 13", cwd=factory) == "CBUF2 (3,12)\n"
    assert isomorph(read_ads(factory / "CBUF2.ADS"), complement(read_ads(factory / "BUF.ADS"), [11, 13]))
    r = run_cli("tct", "project", "X.ADS", "FACT.ADS", "12,99", cwd=factory)
    assert r.returncode == 1 and "error[E919]: NULL: `99` is not an event of FACT" in r.stderr
    assert "help:" in r.stderr and not (factory / "X.ADS").exists()


def test_supreduce_from_condat_supnorm_natobs(factory):
    from lookahead_dsl.automata import meet, minstate, natobs, supnorm

    ok("sync", "FACT.ADS", "MACH1.ADS", "MACH2.ADS", cwd=factory)
    ok("selfloop", "BUFSPEC.ADS", "BUF.ADS", "11", "12", "13", "20", "22", "23", cwd=factory)
    ok("selfloop", "BRSPEC.ADS", "BR.ADS", "10", "11", "12", "20", "21", cwd=factory)
    ok("meet", "SPEC.ADS", "BUFSPEC.ADS", "BRSPEC.ADS", cwd=factory)
    ok("supcon", "SUPER.ADS", "FACT.ADS", "SPEC.ADS", cwd=factory)
    ok("condat", "SUPDAT.TXT", "FACT.ADS", "SUPER.ADS", cwd=factory)
    # Wonham's SIMSUP: three states, and with the plant the supervisor's languages
    assert ok("supreduce", "SIMSUP.ADS", "FACT.ADS", "SUPER.ADS", "SUPDAT.TXT", cwd=factory) == "SIMSUP (3,14)\n"
    fact, sup, small = (read_ads(factory / f"{n}.ADS") for n in ("FACT", "SUPER", "SIMSUP"))
    assert isomorph(minstate(meet(fact, small)), minstate(sup))  # the same closed and marked languages
    r = run_cli("tct", "supreduce", "X.ADS", "FACT.ADS", "SPEC.ADS", "SUPDAT.TXT", cwd=factory)
    assert r.returncode == 1 and "error[E932]: SUPDAT.TXT is not the control data of SPEC.ADS" in r.stderr
    (factory / "BAD.TXT").write_text("SUPDAT\ncontrol data:\n3:  11\n4: eleven\n")
    r = run_cli("tct", "supreduce", "X.ADS", "FACT.ADS", "SUPER.ADS", "BAD.TXT", cwd=factory)
    assert r.returncode == 1 and "BAD.TXT:4:4: error[E931]" in r.stderr and not (factory / "X.ADS").exists()
    assert ok("supnorm", "NORM.ADS", "SPEC.ADS", "FACT.ADS", "12,22", cwd=factory).startswith("NORM (")
    assert isomorph(read_ads(factory / "NORM.ADS"), supnorm(read_ads(factory / "SPEC.ADS"), fact, [12, 22]))
    out = json.loads(ok("natobs", "OBS.ADS", "EXT.ADS", "FACT.ADS", "10", "--json", cwd=factory))
    observed, image = natobs(fact, [10])
    assert out["image"] == image and isomorph(read_ads(factory / "OBS.ADS"), observed)
    assert sorted(read_ads(factory / "EXT.ADS").events) == image
