"""Automaton files in and out: TCT ADS, libFAUDES ``.gen``, TCT control data.

A stage below the language, so that a spec may load an automaton from a
file; it knows the kernel and the diagnostics, nothing else.
"""

from pathlib import Path

from ..automata import Automaton
from .ads import AdsExport, ads_text, parse_ads, read_ads, tct_order, write_ads, write_state_map
from .condat import condat_text, parse_condat, read_condat
from .gen import event_from_gen_name, gen_event_name, gen_text, write_gen
from .gen_reader import parse_gen, read_gen

__all__ = [
    "AdsExport",
    "ads_text",
    "parse_ads",
    "read_ads",
    "tct_order",
    "write_ads",
    "write_state_map",
    "event_from_gen_name",
    "gen_event_name",
    "gen_text",
    "write_gen",
    "parse_gen",
    "read_gen",
    "is_gen",
    "read_automaton",
    "condat_text",
    "parse_condat",
    "read_condat",
]


def is_gen(path: str | Path) -> bool:
    """Whether ``path`` names a libFAUDES file (``.gen``, any case)."""
    return Path(path).suffix.lower() == ".gen"


def read_automaton(path: str | Path, state_map: bool = False) -> Automaton:
    """Read a ``.gen`` file, or else a TCT ADS file (with its state map
    ``NAME.json`` when ``state_map``)."""
    return read_gen(path) if is_gen(path) else read_ads(path, state_map=state_map)
