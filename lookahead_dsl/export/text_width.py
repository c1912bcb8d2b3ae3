"""How wide a line of text is drawn, for pictures laid out by hand (the
replay's SVG): a generous estimate, so that what is placed by it fits in
the fonts a browser may pick for ``Helvetica, Arial, sans-serif``.

Advances are in ems, at or above those of Helvetica, Arial and DejaVu Sans
(the widest of the usual fallbacks) for each kind of character; anything
else counts one em.

>>> text_width("1 → 18", 10) > text_width("1 - 18", 10)
True
"""

from __future__ import annotations

_NARROW = frozenset(" .,;:!'|ijlI()[]{}·-")
_ADVANCE = {"digit": 0.64, "narrow": 0.42, "lower": 0.66, "upper": 0.8, "arrow": 0.84}


def _kind(char: str) -> str | None:
    if char.isdigit():
        return "digit"
    if char in _NARROW:
        return "narrow"
    if char in "→←↑↓":
        return "arrow"
    if char.isascii() and char.islower():
        return "lower"
    if char.isascii() and char.isupper():
        return "upper"
    return None


def text_width(text: str, size: float, bold: bool = False) -> float:
    """The width in user units of ``text`` at font size ``size``."""
    ems = sum(_ADVANCE.get(_kind(c) or "", 1.0) for c in text)
    return ems * size * (1.08 if bold else 1.0)
