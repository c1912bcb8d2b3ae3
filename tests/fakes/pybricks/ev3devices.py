"""Fake pybricks.ev3devices: the colour sensor looks at the simulated floor."""

from . import _sim
from ._common import Motor as _Motor
from .parameters import Color as _Color


class Motor(_Motor):
    pass


class ColorSensor:
    def __init__(self, port):
        self._port = port.name
        _sim.world().sensor_point(self._port)  # OSError when nothing is there

    def reflection(self):
        return _sim.world().reflection(self._port)

    def rgb(self):
        return _sim.world().rgb(self._port)

    def color(self):
        world = _sim.world()
        if world.coverage(self._port) < 0.5:
            return _Color.WHITE
        return _Color.BLUE if world.cfg["line_color"] == "blue" else _Color.BLACK
