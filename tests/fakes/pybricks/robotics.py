"""Fake pybricks.robotics: DriveBase moves the simulated robot."""

from . import _sim


class DriveBase:
    def __init__(self, left_motor, right_motor, wheel_diameter, axle_track):
        for value in (wheel_diameter, axle_track):
            if not isinstance(value, int):
                raise TypeError("can't convert float to int")
        self._start_mm = _sim.world().odo_mm
        self._start_deg = _sim.world().odo_deg

    def drive(self, drive_speed, turn_rate):
        for value in (drive_speed, turn_rate):
            if not isinstance(value, int):
                raise TypeError("can't convert float to int")
        _sim.world().command(drive_speed, turn_rate)

    def stop(self):
        _sim.world().command(0, 0)

    def distance(self):
        return int(round(_sim.world().odo_mm - self._start_mm))

    def angle(self):
        return int(round(_sim.world().odo_deg - self._start_deg))

    def reset(self):
        self._start_mm = _sim.world().odo_mm
        self._start_deg = _sim.world().odo_deg
