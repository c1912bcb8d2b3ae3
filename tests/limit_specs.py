"""Inputs at and past the readers' limits, shared by the attack suite
(tests/test_reader_attacks.py) and benchmarks/limits.py."""

from __future__ import annotations

import random


def crossing_robot(rows: int, cols: int, extra: str = "") -> str:
    """A spec whose robot's two legs each cross the whole grid: the largest
    model one task gives (start and goal top left, the rack bottom right)."""
    rack = (rows - 2) * cols + cols  # the last column, one row above the bottom
    return (f"warehouse {{ grid {rows} x {cols}  storage {rack} }}\n"
            f"robot 1 {{ start 1  item {rack}  goal 1 }}\n{extra}")


def consts(n: int, name: str = "C{i}") -> str:
    """``n`` lines ``const C0 = 0``, ... (the same name each time if ``name`` has no ``{i}``)."""
    return "".join(f"const {name.format(i=i)} = {i}\n" for i in range(n))


def doubling(n: int) -> str:
    """``const L0 = 1 2`` and ``n`` constants that each double the one before."""
    lines = ["const L0 = 1 2"] + [f"const L{k} = L{k - 1} L{k - 1}" for k in range(1, n + 1)]
    return "\n".join(lines) + f"\nwarehouse {{ grid 7 x 10  blocked L{n} }}\n"


def ads(name: str, states: int, labels: list[int], seed: int) -> str:
    """An ADS automaton: a cycle on the first label, random moves on the others."""
    rnd = random.Random(seed)
    lines = [name, "State size:", str(states), "Marker states:", "0", "Transitions:"]
    for s in range(states):
        lines.append(f"{s} {labels[0]} {(s + 1) % states}")
        lines += [f"{s} {label} {rnd.randrange(states)}" for label in labels[1:]]
    return "\n".join(lines) + "\n"
