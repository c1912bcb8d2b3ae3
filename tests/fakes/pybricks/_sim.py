"""The simulated world behind the fake pybricks: pose, time, floor, trace.

Coordinates: x east, y south, in millimetres; line intersections at
multiples of ``cell_mm``.  Heading in degrees clockwise from north.
"""

import json
import math
import os
import random
import time

DEFAULTS = {
    "x": 0.0,
    "y": 0.0,
    "heading": 180.0,  # initial pose of the axle's middle
    "cell_mm": 300.0,
    "line_width": 20.0,  # lines along every row and column
    "line_color": "black",  # "black" or "blue" tape on a white floor
    "spot_radius": 4.0,  # the sensor's light spot
    "sensor_offset": 60.0,  # sensors this far ahead of the axle ...
    "sensor_spacing": 40.0,  # ... and this far apart, side by side
    "sensors": {"S1": "left", "S4": "right"},
    "wheel_scale": 1.0,  # true wheel diameter / programmed wheel diameter
    "axle_scale": 1.0,  # true axle track / programmed axle track
    "motor_lag_ms": 0.0,  # first-order lag of the wheel speeds
    "noise": 0.0,  # standard deviation of sensor readings, in percent
    "seed": 0,
    "speedup": 20.0,  # simulated time runs this many times faster than real
    "max_ms": 600000,  # end the program after this much simulated time
    "trace": None,  # file for the JSON-lines trace
    "bt_port": None,  # loopback TCP port standing in for the Bluetooth host
}

FLOOR = {"black": (85.0, (80.0, 82.0, 85.0)), "blue": (85.0, (80.0, 82.0, 85.0))}
LINE = {"black": (8.0, (6.0, 6.0, 7.0)), "blue": (30.0, (8.0, 18.0, 55.0))}


def _coverage(offset, radius, width):
    """Fraction of a spot of ``radius`` at ``offset`` from a line's middle
    that lies on the line (1-D)."""
    lo = max(offset - radius, -width / 2)
    hi = min(offset + radius, width / 2)
    return max(0.0, hi - lo) / (2 * radius)


class World:
    def __init__(self, config):
        self.cfg = dict(DEFAULTS)
        self.cfg.update(config)
        c = self.cfg
        self.x, self.y, self.h = float(c["x"]), float(c["y"]), float(c["heading"])
        self.now = 0.0  # simulated milliseconds
        self.cmd_v = 0.0  # commanded (programmed units)
        self.cmd_w = 0.0
        self.v = 0.0  # actual, programmed units (what the motors turn)
        self.w = 0.0
        self.odo_mm = 0.0  # what DriveBase.distance()/angle() report
        self.odo_deg = 0.0
        self.mode = "stop"
        self.resting = True
        self.rng = random.Random(c["seed"])
        self.trace = open(c["trace"], "a", encoding="utf-8") if c["trace"] else None  # noqa: SIM115 - open for the run
        self.log("start")

    # -- trace ---------------------------------------------------------------
    def log(self, kind, **extra):
        if self.trace is None:
            return
        rec = {
            "t": round(self.now, 1),
            "kind": kind,
            "x": round(self.x, 2),
            "y": round(self.y, 2),
            "h": round(self.h % 360, 2),
        }
        rec.update(extra)
        self.trace.write(json.dumps(rec) + "\n")
        self.trace.flush()

    # -- motion --------------------------------------------------------------
    def command(self, v, w):
        self.cmd_v, self.cmd_w = float(v), float(w)
        mode = "stop" if v == 0 and w == 0 else "turn" if v == 0 else "drive" if v > 0 else "back"
        if mode != self.mode:
            self.mode = mode
            self.resting = False
            self.log(mode, v=v, w=w)

    def _substep(self, dt):
        lag = self.cfg["motor_lag_ms"]
        k = 1.0 if lag <= 0 else 1.0 - math.exp(-dt / lag)
        self.v += (self.cmd_v - self.v) * k
        self.w += (self.cmd_w - self.w) * k
        self.odo_mm += self.v * dt / 1000
        self.odo_deg += self.w * dt / 1000
        true_v = self.v * self.cfg["wheel_scale"]
        true_w = self.w * self.cfg["wheel_scale"] / self.cfg["axle_scale"]
        if true_v < -1e-6:
            self.log("backwards", v=true_v)
        rad = math.radians(self.h)
        self.x += true_v * math.sin(rad) * dt / 1000
        self.y -= true_v * math.cos(rad) * dt / 1000
        self.h += true_w * dt / 1000
        if self.mode == "stop" and not self.resting and abs(self.v) < 0.5 and abs(self.w) < 0.5:
            self.resting = True
            self.log("rest")

    def advance(self, ms):
        steps = max(1, int(math.ceil(ms / 2.0)))
        for _ in range(steps):
            self._substep(ms / steps)
        self.now += ms
        if self.now > self.cfg["max_ms"]:
            self.log("timeout")
            raise SystemExit(3)
        speedup = self.cfg["speedup"]
        if speedup > 0:
            time.sleep(ms / 1000.0 / speedup)

    # -- sensors -------------------------------------------------------------
    def sensor_point(self, port):
        side = self.cfg["sensors"].get(port)
        if side is None:
            raise OSError("no colour sensor on port " + port)
        rad = math.radians(self.h)
        fx, fy = math.sin(rad), -math.cos(rad)
        rx, ry = math.cos(rad), math.sin(rad)
        lateral = self.cfg["sensor_spacing"] / 2 * (-1 if side == "left" else 1)
        off = self.cfg["sensor_offset"]
        return self.x + off * fx + lateral * rx, self.y + off * fy + lateral * ry

    def coverage(self, port):
        px, py = self.sensor_point(port)
        cell = self.cfg["cell_mm"]
        dx = px - round(px / cell) * cell
        dy = py - round(py / cell) * cell
        r, w = self.cfg["spot_radius"], self.cfg["line_width"]
        cx, cy = _coverage(dx, r, w), _coverage(dy, r, w)
        return 1 - (1 - cx) * (1 - cy)

    def _mix(self, floor, line, c):
        value = floor + (line - floor) * c
        if self.cfg["noise"]:
            value += self.rng.gauss(0, self.cfg["noise"])
        return int(round(min(100.0, max(0.0, value))))

    def reflection(self, port):
        c = self.coverage(port)
        colour = self.cfg["line_color"]
        return self._mix(FLOOR[colour][0], LINE[colour][0], c)

    def rgb(self, port):
        c = self.coverage(port)
        colour = self.cfg["line_color"]
        return tuple(self._mix(f, l, c) for f, l in zip(FLOOR[colour][1], LINE[colour][1]))


_world = None


def world():
    """The one world of this process, made from $FAKE_EV3 on first use."""
    global _world
    if _world is None:
        _world = World(json.loads(os.environ.get("FAKE_EV3", "{}")))
    return _world
