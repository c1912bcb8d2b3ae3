"""Inputs at and past the readers' limits, shared by the attack suite
(tests/test_reader_attacks.py) and benchmarks/limits.py."""

from __future__ import annotations

import random


def crossing_robot(rows: int, cols: int, extra: str = "") -> str:
    """A spec whose robot's two legs each cross the whole grid: the largest
    model one task gives (start and goal top left, the rack bottom right)."""
    rack = (rows - 2) * cols + cols  # the last column, one row above the bottom
    return f"warehouse {{ grid {rows} x {cols}  storage {rack} }}\nrobot 1 {{ start 1  item {rack}  goal 1 }}\n{extra}"


def crossing_robots(rows: int, cols: int, robots: int, extra: str = "") -> str:
    """:func:`crossing_robot` for ``robots`` robots side by side on the top row:
    each searches the whole grid twice."""
    rack = (rows - 2) * cols + cols
    lines = [f"warehouse {{ grid {rows} x {cols}  storage {rack} }}"]
    lines += [f"robot {k} {{ start {k}  item {rack}  goal {k} }}" for k in range(1, robots + 1)]
    return "\n".join(lines) + "\nmutex cells except waiting delivery\n" + extra


def crossing_tasks(rows: int, cols: int, tasks: int) -> str:
    """One robot with ``tasks`` tasks whose legs cross the grid (one large model)."""
    rack = (rows - 2) * cols + cols
    body = "\n".join(f"  task {{ start 1  item {rack}  goal 1 }}" for _ in range(tasks))
    return f"warehouse {{ grid {rows} x {cols}  storage {rack} }}\nrobot 1 {{\n{body}\n}}\n"


def one_move_robots(rows: int, cols: int, robots: int) -> str:
    """``robots`` robots without an item, each one move south (many small models)."""
    lines = [f"warehouse {{ grid {rows} x {cols} }}"]
    lines += [f"robot {k} {{ start {k}  goal {k + cols} }}" for k in range(1, robots + 1)]
    return "\n".join(lines) + "\nmutex cells except waiting delivery\n"


def random_fleets(seed: int, count: int):
    """``count`` small random warehouses (racks, blocked cells) with 1 to 4
    robots of 1 to 3 tasks each, with and without items, as checked models."""
    from lookahead_dsl.semantics import load_text

    rnd = random.Random(seed)
    made = 0
    while made < count:
        rows, cols = rnd.randint(3, 9), rnd.randint(3, 9)
        cells = list(range(1, rows * cols + 1))
        walls = rnd.sample(cells, rnd.randint(0, len(cells) // 4))
        racks = [c for c in walls if rnd.random() < 0.5]
        blocked = [c for c in walls if c not in racks]
        free = [c for c in cells if c not in walls]
        if len(free) < 4:
            continue
        lines = [
            f"warehouse {{ grid {rows} x {cols}"
            + (f"  storage {' '.join(map(str, racks))}" if racks else "")
            + (f"  blocked {' '.join(map(str, blocked))}" if blocked else "")
            + " }"
        ]
        for k in range(1, rnd.randint(1, 4) + 1):
            tasks = []
            for _ in range(rnd.randint(1, 3)):
                item = f" item {rnd.choice(racks)}" if racks and rnd.random() < 0.6 else ""
                tasks.append(f"task {{ start {rnd.choice(free)}{item}  goal {rnd.choice(free)} }}")
            lines.append(f"robot {k} {{ {' '.join(tasks)} }}")
        lines.append("mutex cells except waiting delivery")
        try:
            model = load_text("\n".join(lines) + "\n")
        except Exception:  # unreachable cells, racks that cannot be entered, ...: draw again
            continue
        made += 1
        yield model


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
