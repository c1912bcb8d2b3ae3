"""The fake pybricks offers nothing that pybricks==2.0.0.post2 lacks, with the
same signatures; and its simulation behaves like a robot on the grid."""

from __future__ import annotations

import ast
import enum
import importlib
import importlib.util
import inspect
import math
import sys
from pathlib import Path

import pytest
from conftest import require_module

FAKE = Path(__file__).resolve().parent / "fakes" / "pybricks"
MODULES = ("_common", "hubs", "ev3devices", "parameters", "tools", "robotics", "messaging")
# In pybricks 2.0.0.post2 the .py files swap close()/server_close() between
# the Bluetooth server and client; the .pyi and the v2.0 firmware agree that
# the client has close(), so that one is checked against the .pyi only.
PYI_ONLY = {("messaging", "BluetoothMailboxClient", "close")}


def _load_fake():
    if "fake_pybricks" not in sys.modules:
        spec = importlib.util.spec_from_file_location(
            "fake_pybricks", FAKE / "__init__.py", submodule_search_locations=[str(FAKE)]
        )
        module = importlib.util.module_from_spec(spec)
        sys.modules["fake_pybricks"] = module
        spec.loader.exec_module(module)
    return {m: importlib.import_module(f"fake_pybricks.{m}") for m in MODULES}


def _public(module):
    return {
        n: v for n, v in vars(module).items() if not n.startswith("_") and (inspect.isclass(v) or inspect.isfunction(v))
    }


def _shape(fn) -> list[tuple]:
    out = []
    for p in inspect.signature(fn).parameters.values():
        default = None if p.default is inspect.Parameter.empty else str(p.default)
        out.append((p.name, p.kind, default))
    return out


def _members(cls) -> dict:
    """Public members the fake class itself offers (its own and inherited fake ones)."""
    out = {}
    for klass in reversed(cls.__mro__):
        if klass.__module__.startswith("fake_pybricks"):
            out.update(
                {
                    n: v
                    for n, v in vars(klass).items()
                    if n == "__init__" or n in ("__enter__", "__exit__") or not n.startswith("_")
                }
            )
    return out


def _pyi_defs() -> dict[tuple[str, str], list[list[str]]]:
    """(class, method) -> parameter-name lists of every def (overloads too) in
    the installed .pyi files."""
    real = require_module("pybricks")
    out: dict = {}
    for path in sorted(Path(list(real.__path__)[0]).glob("*.pyi")):
        _collect(ast.parse(path.read_text(encoding="utf-8")), out)
    return out


def _collect(tree, out) -> None:
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    names = [a.arg for a in item.args.args + item.args.kwonlyargs]
                    out.setdefault((node.name, item.name), []).append(names)
        elif isinstance(node, ast.FunctionDef):
            out.setdefault(("", node.name), []).append([a.arg for a in node.args.args])


def test_every_fake_class_method_and_parameter_exists_in_pybricks_2_0():
    fake = _load_fake()
    checked = 0
    pyi = _pyi_defs()
    for mod_name, module in fake.items():
        real = importlib.import_module(f"pybricks.{mod_name}")
        for name, obj in _public(module).items():
            assert hasattr(real, name), f"pybricks.{mod_name} has no {name}"
            real_obj = getattr(real, name)
            if inspect.isfunction(obj):
                assert _shape(obj) == _shape(real_obj), f"{mod_name}.{name}"
                assert [p[0] for p in _shape(obj)] in pyi[("", name)]
                checked += 1
                continue
            if issubclass(obj, enum.Enum):
                for member in obj:
                    assert member.name in real_obj.__members__, f"{name}.{member.name}"
                    checked += 1
                continue
            for attr, value in _members(obj).items():
                where = f"{mod_name}.{name}.{attr}"
                if not callable(value):  # an attribute such as EV3Brick.speaker
                    assert type(getattr(real_obj, attr)).__name__ == type(value).__name__, where
                    checked += 1
                    continue
                params = [p[0] for p in _shape(value)]
                if attr == "__init__" and real_obj.__init__ is object.__init__:
                    assert params == ["self"], f"{where}: pybricks takes no arguments"
                    checked += 1
                    continue
                if (mod_name, name, attr) not in PYI_ONLY:
                    assert hasattr(real_obj, attr), f"pybricks has no {where}"
                    assert _shape(value) == _shape(getattr(real_obj, attr)), where
                if attr != "__init__" or (name, attr) in pyi:
                    assert params in pyi.get((name, attr), []) or _inherited_in_pyi(pyi, real_obj, attr, params), (
                        f"{where}{params} not in the .pyi"
                    )
                checked += 1
    assert checked > 40


def _inherited_in_pyi(pyi, real_cls, attr, params) -> bool:
    return any(params in pyi.get((base.__name__, attr), []) for base in real_cls.__mro__)


def _world(**config):
    fake = _load_fake()
    sim = importlib.import_module("fake_pybricks._sim")
    sim._world = sim.World(dict(config, speedup=0))
    return fake, sim._world


def test_drive_integrates_the_pose_and_wait_advances_time():
    fake, world = _world(x=0, y=0, heading=90)
    motor = fake["ev3devices"].Motor(fake["parameters"].Port.B)
    base = fake["robotics"].DriveBase(motor, motor, 56, 114)
    clock = fake["tools"].StopWatch()
    base.drive(100, 0)
    fake["tools"].wait(1000)
    assert clock.time() == 1000
    assert (round(world.x, 3), round(world.y, 3)) == (100.0, 0.0)  # heading east
    assert base.distance() == 100
    base.drive(0, 90)
    fake["tools"].wait(1000)
    assert base.angle() == 90 and round(world.h % 360, 3) == 180.0  # clockwise: now south
    base.drive(50, 0)
    fake["tools"].wait(2000)
    assert (round(world.x, 3), round(world.y, 3)) == (100.0, 100.0)
    with pytest.raises(TypeError):
        base.drive(1.5, 0)


def test_calibration_errors_change_the_true_motion_not_the_odometry():
    fake, world = _world(x=0, y=0, heading=0, wheel_scale=1.1, axle_scale=0.9)
    motor = fake["ev3devices"].Motor(fake["parameters"].Port.B)
    base = fake["robotics"].DriveBase(motor, motor, 56, 114)
    base.drive(0, 90)
    fake["tools"].wait(1000)
    assert base.angle() == 90
    assert math.isclose(world.h, 90 * 1.1 / 0.9, rel_tol=1e-9)


def test_colour_sensors_see_the_lines_under_them():
    fake, world = _world(x=300, y=300, heading=0, line_width=20, sensor_offset=60, sensor_spacing=40)
    port = fake["parameters"].Port
    left = fake["ev3devices"].ColorSensor(port.S1)
    right = fake["ev3devices"].ColorSensor(port.S4)
    # Centred on a north-south line: both sensors beside it, on the floor.
    assert left.reflection() == right.reflection() == 85
    world.x += 15  # the line is now under the left sensor
    assert left.reflection() < 30 < right.reflection()
    world.x -= 15
    world.y = 300 + 60  # the sensors are on the east-west line: an intersection
    assert left.reflection() < 30 and right.reflection() < 30
    assert left.color() == fake["parameters"].Color.BLACK
    with pytest.raises(OSError):
        fake["ev3devices"].ColorSensor(port.S2)


def test_blue_lines_show_in_rgb():
    fake, world = _world(x=300, y=360, heading=0, line_color="blue")
    sensor = fake["ev3devices"].ColorSensor(fake["parameters"].Port.S1)
    r, g, b = sensor.rgb()
    assert r < 30 and b > r
    world.y = 450
    assert sensor.rgb()[0] > 70 and sensor.color() == fake["parameters"].Color.WHITE
