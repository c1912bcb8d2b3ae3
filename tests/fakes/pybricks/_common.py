"""Fake pybricks._common: motors, speaker and light."""

from . import _sim
from .parameters import Direction


class DCMotor:
    def __init__(self, port, positive_direction=Direction.CLOCKWISE):
        self._port = port
        self._direction = positive_direction

    def stop(self):
        pass


class Motor(DCMotor):
    def __init__(self, port, positive_direction=Direction.CLOCKWISE, gears=None):
        super().__init__(port, positive_direction)


class Speaker:
    def beep(self, frequency=500, duration=100):
        world = _sim.world()
        world.log("beep", frequency=frequency)
        world.advance(duration)


class ColorLight:
    def on(self, color):
        _sim.world().log("light", color=str(color))

    def off(self):
        _sim.world().log("light", color=None)
