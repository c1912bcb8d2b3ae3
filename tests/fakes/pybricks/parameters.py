"""Fake pybricks.parameters: the constants the generated programs use."""

from enum import Enum as _Enum


class _FakeEnum(_Enum):
    def __str__(self):
        return f"{type(self).__name__}.{self.name}"

    def __repr__(self):
        return str(self)


class Color(_FakeEnum):
    BLACK = 1
    BLUE = 2
    GREEN = 3
    YELLOW = 4
    RED = 5
    WHITE = 6
    BROWN = 7
    ORANGE = 8
    PURPLE = 9


class Port(_FakeEnum):
    A = ord("A")
    B = ord("B")
    C = ord("C")
    D = ord("D")
    S1 = ord("1")
    S2 = ord("2")
    S3 = ord("3")
    S4 = ord("4")


class Stop(_FakeEnum):
    COAST = 0
    BRAKE = 1
    HOLD = 2


class Direction(_FakeEnum):
    CLOCKWISE = 0
    COUNTERCLOCKWISE = 1
