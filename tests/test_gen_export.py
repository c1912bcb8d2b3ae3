"""The libFAUDES files of a build work in libFAUDES: an event has one name in
every file, and libFAUDES' own ``SupCon`` on the exported plant and spec
gives the exported supervisor's language (``LanguageEquality``).

Every spec of specs/ within the default state budget is built; the paper's
Remark 2 spec (425,000 plant states, 114 MB of ``.gen`` text that libFAUDES
reads in about two minutes) only with ``LOOKAHEAD_LARGE=1``.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pytest
from conftest import ROOT, require_module

from lookahead_dsl import api
from lookahead_dsl.cli.build import build_automata, write_all
from lookahead_dsl.formats.gen import gen_event_name

SPECS = sorted((ROOT / "specs").glob("*.des"))
LARGE = {"paper_remark2.des"}
BUDGET = api.DEFAULT_BUDGET


def _supervisors(model, named) -> list[tuple[str, str, str]]:
    """``(plant, spec, supervisor)`` names: the warehouse's, and every
    ``supervisor X = supcon(P, S)`` of a generic spec."""
    found = []
    if all(n in named for n in ("PLANT", "SPEC", "SUPER")):
        found.append(("PLANT", "SPEC", "SUPER"))
    found += [(c.args[0], c.args[1], c.name) for c in model.compositions if c.op == "supcon"]
    return found


@pytest.mark.parametrize("spec", [p.name for p in SPECS])
def test_one_name_per_event_in_every_file_of_a_build(spec):
    model = api.load(str(ROOT / "specs" / spec))
    named, _ = build_automata(model, 40_000)  # the robots of every fleet; products up to 40,000 states
    symbols: dict[int, set[str]] = {}
    for g in named.values():
        for label, ev in g.events.items():
            symbols.setdefault(label, set()).add(gen_event_name(ev))
    assert symbols
    assert {label: names for label, names in symbols.items() if len(names) > 1} == {}


_checked: set[str] = set()  # digests of (plant, spec, supervisor) files already compared


@pytest.mark.parametrize("spec", [p.name for p in SPECS])
def test_libfaudes_supcon_on_the_exported_files_gives_the_exported_supervisor(spec, tmp_path):
    if spec in LARGE and os.environ.get("LOOKAHEAD_LARGE") != "1":
        pytest.skip(f"{spec}: about six minutes in libFAUDES; run with LOOKAHEAD_LARGE=1")
    faudes = require_module("faudes")
    model = api.load(str(ROOT / "specs" / spec))
    named, _ = build_automata(model, BUDGET)
    triples = _supervisors(model, named)
    if not triples:
        assert not any(c.op == "supcon" for c in model.compositions)
        assert model.warehouse is None or "PLANT" not in named  # over the budget: nothing to compare
        pytest.skip(f"{spec}: no supervisor within {BUDGET:,} states")
    write_all(named, ["gen"], tmp_path)
    for plant, spec_name, sup in triples:
        files = [tmp_path / f"{n}.gen" for n in (plant, spec_name, sup)]
        digest = hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest()
        if digest in _checked:  # another spec of specs/ exports the very same files
            continue
        fplant, fspec, fsup = (faudes.System(str(f)) for f in files)
        result = faudes.System()
        faudes.SupCon(fplant, fspec, result)
        assert result.Size() == named[sup].num_states
        assert result.TransRelSize() == named[sup].num_transitions
        assert faudes.LanguageEquality(result, fsup), (spec, sup)
        _checked.add(digest)


def test_the_gen_files_name_selfloop_events_as_their_automata_do(tmp_path):
    """The Small Factory's specs add events by number (`selfloop(BUF, [11, ...])`):
    they carry the plant's names (`start1_11`), not bare numbers (`e11`)."""
    model = api.load(str(ROOT / "specs" / "small_factory.des"))
    named, _ = build_automata(model, BUDGET)
    write_all(named, ["gen"], tmp_path)
    text = Path(tmp_path / "SPEC.gen").read_text()
    alphabet = text.split("<Alphabet>")[1].split("</Alphabet>")[0].split()
    assert alphabet == [
        "finish1_10",
        "start1_11",
        "+C+",
        "break1_12",
        "repair1_13",
        "+C+",
        "finish2_20",
        "start2_21",
        "+C+",
        "break2_22",
        "repair2_23",
        "+C+",
    ]
