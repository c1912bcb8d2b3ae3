"""Fake pybricks.hubs."""

from ._common import ColorLight as _ColorLight
from ._common import Speaker as _Speaker


class EV3Brick:
    speaker = _Speaker()
    light = _ColorLight()
