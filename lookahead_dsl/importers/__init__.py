"""Other formats read into a warehouse model: the MovingAI grid benchmarks.

:func:`read_map` and :func:`read_scenario` read ``.map`` and ``.scen`` files
(bounded, with positioned diagnostics E940-E945); :func:`movingai_model`
makes the model, :func:`movingai_spec` its ``.des`` text.
"""

from .movingai import MAX_BYTES, Agent, GridMap, parse_map, parse_scenario, read_map, read_scenario
from .movingai_warehouse import (
    IMPORT_LOOKAHEAD,
    Crop,
    Imported,
    ImportOptionError,
    lookahead_line,
    movingai_model,
    movingai_spec,
)

__all__ = [
    "IMPORT_LOOKAHEAD",
    "MAX_BYTES",
    "Agent",
    "Crop",
    "GridMap",
    "ImportOptionError",
    "Imported",
    "lookahead_line",
    "movingai_model",
    "movingai_spec",
    "parse_map",
    "parse_scenario",
    "read_map",
    "read_scenario",
]
