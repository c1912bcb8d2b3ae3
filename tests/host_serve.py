"""Runs `lookahead serve` (argv as for the CLI) for the host tests.

While the language front end (``api.load``) is not in this tree, the case
study's model is built in Python (tests/firmware_support.py) instead of
being read from the file; with it, the file is read as usual.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from lookahead_dsl import api  # noqa: E402
from lookahead_dsl.cli import main, serve  # noqa: E402

if not hasattr(api, "load"):
    from host_specs import fallback_model  # noqa: E402

    serve._load = fallback_model

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
