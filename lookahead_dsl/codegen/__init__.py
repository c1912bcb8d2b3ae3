"""Code generation: one EV3 MicroPython program per robot (jinja2 templates).

``stubs/`` holds the ``.pyi`` files for the MicroPython modules the programs
use (``usocket``, ``uselect``, ``ujson``), for checking them with mypy
against the ``pybricks==2.0.0.post2`` stubs.
"""

from __future__ import annotations

from pathlib import Path

from .firmware import BLUETOOTH_FORM, generate_firmware, is_bluetooth_address, render_robot

STUBS = Path(__file__).resolve().parent / "stubs"

__all__ = ["BLUETOOTH_FORM", "generate_firmware", "is_bluetooth_address", "render_robot", "STUBS"]
