"""Every option of the language, once: a ``Literal`` type and its values.

The model's fields are typed with these; the checks, the online
supervisor's settings, the choice policies, the command line's choices and
the firmware generator take their lists from here (``get_args``), and
tests/test_lang_options.py keeps the grammar's spelled options in agreement
with them.
"""

from __future__ import annotations

from typing import Literal, TypeVar, get_args

T = TypeVar("T", bound=str)

# The lookahead line.
Attitude = Literal["optimistic", "conservative"]
Reading = Literal["window", "horizon", "local"]
PathMode = Literal["shortest", "slack"]
Choice = Literal["smallest", "largest", "random", "progress", "late"]
Guard = Literal["off", "filter", "rescue", "plan"]
# Robots, the grid and changes during a run.
Direction = Literal["north", "east", "south", "west"]
FailMode = Literal["remove", "obstacle"]
Area = Literal["waiting", "delivery"]
Control = Literal["controllable", "uncontrollable"]
# Plain automata.
Role = Literal["plant", "spec", "supervisor", "automaton"]
# Settings blocks.
Transport = Literal["tcp", "bluetooth"]
OnSilence = Literal["wait", "remove"]
LineColor = Literal["black", "blue"]
MotorPort = Literal["A", "B", "C", "D"]
SensorPort = Literal["S1", "S2", "S3", "S4"]

ATTITUDES: tuple[Attitude, ...] = get_args(Attitude)
READINGS: tuple[Reading, ...] = get_args(Reading)
PATH_MODES: tuple[PathMode, ...] = get_args(PathMode)
CHOICES: tuple[Choice, ...] = get_args(Choice)
GUARDS: tuple[Guard, ...] = get_args(Guard)
DIRECTIONS: tuple[Direction, ...] = get_args(Direction)
FAIL_MODES: tuple[FailMode, ...] = get_args(FailMode)
AREAS: tuple[Area, ...] = get_args(Area)
CONTROLS: tuple[Control, ...] = get_args(Control)
ROLES: tuple[Role, ...] = get_args(Role)
TRANSPORTS: tuple[Transport, ...] = get_args(Transport)
ON_SILENCE: tuple[OnSilence, ...] = get_args(OnSilence)
LINE_COLORS: tuple[LineColor, ...] = get_args(LineColor)
MOTOR_PORTS: tuple[MotorPort, ...] = get_args(MotorPort)
SENSOR_PORTS: tuple[SensorPort, ...] = get_args(SensorPort)


def member(text: str, allowed: tuple[T, ...]) -> T | None:
    """``text`` as one of ``allowed`` (typed as their ``Literal``), or None."""
    for value in allowed:
        if value == text:
            return value
    return None


def require(text: str, allowed: tuple[T, ...], what: str) -> T:
    """``text`` as one of ``allowed``; ``ValueError`` naming ``what`` otherwise."""
    found = member(text, allowed)
    if found is None:
        raise ValueError(f"unknown {what} {text!r} (choose from {', '.join(allowed)})")
    return found


def spelled(text: str, allowed: tuple[T, ...], where: object) -> T:
    """A word the grammar spells (a direction, a fail mode, ...) as one of
    ``allowed``; that it is not would be a grammar and types out of step
    (tests/test_lang_options.py), not the user's mistake."""
    found = member(text, allowed)
    assert found is not None, f"{where}: `{text}` is spelled by the grammar but not one of {allowed}"
    return found
