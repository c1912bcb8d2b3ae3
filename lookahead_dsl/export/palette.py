"""The colours every warehouse picture shares: the grid (``render --grid``)
and the replay (``render --replay``) draw robot ``n`` in the same colour, and
racks, blocked cells and the waiting and delivery bands alike."""

from __future__ import annotations

PALETTE = (
    "#d62728",
    "#1f77b4",
    "#2ca02c",
    "#ff7f0e",
    "#9467bd",
    "#17becf",
    "#e377c2",
    "#8c564b",
    "#bcbd22",
    "#7f7f7f",
    "#393b79",
    "#637939",
    "#8c6d31",
    "#843c39",
    "#7b4173",
    "#3182bd",
    "#e6550d",
    "#31a354",
    "#756bb1",
    "#636363",
)
RACK = "#2b2b2b"
BLOCKED = "#b0b0b0"
LANE = "#e6eef7"  # one-way lane cells in the fleet replay
BAND = "#eeeeee"
OUTLINE = "#555555"
DISABLED = "#e00000"


def robot_colour(index: int) -> str:
    """The ``index``-th colour (0-based), cycling the palette."""
    return PALETTE[index % len(PALETTE)]


def colour_of_robot(robot: int) -> str:
    """The colour of robot number ``robot`` (robot 1 takes the first colour)."""
    return robot_colour(robot - 1)


def tint(colour: str, amount: float = 0.3) -> str:
    """``colour`` mixed with white: ``amount`` of the colour is kept."""
    rgb = [int(colour[i : i + 2], 16) for i in (1, 3, 5)]
    return "#" + "".join(f"{round(255 - (255 - c) * amount):02x}" for c in rgb)
