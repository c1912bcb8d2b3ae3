"""What the permit server keeps besides the fleet: its options, one session per
connection, the figures it counts, and the robots it may send permits to."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .links import Link


@dataclass
class ServerOptions:
    """Where and how the server listens."""

    host: str = "127.0.0.1"
    port: int = 5050
    heartbeat: float = 1.0  # seconds; silence for 3 periods stops a robot
    on_silence: str = "wait"  # or "remove"
    transport: str = "tcp"  # "tcp", "bluetooth", or "mailbox-tcp" (mailbox frames over TCP)
    max_clients: int | None = None  # None: the fleet's robots + SPARE_CLIENTS
    hello_timeout: float = 3.0  # seconds a connection has to say a valid hello


@dataclass(eq=False)
class Session:
    """One open connection (a robot once its hello is accepted)."""

    link: Link
    robot: int | None = None
    closing: bool = False


@dataclass
class Stats:
    """What the server counts while it runs (the CLI prints them at the end)."""

    latencies: list[float] = field(default_factory=list)  # seconds per done: check, log, apply, decide
    supervisor: list[float] = field(default_factory=list)  # of which in the supervisor, per done
    cpu: list[float] = field(default_factory=list)  # the CPU time of the same (a loaded machine's
    # wall clock also counts the time other processes had the core)
    to_permit: list[float] = field(default_factory=list)  # seconds from reading a done to a permit it
    # let go, on the wire: the decision, the group commit's fsync and the other reports of its turn
    moving: list[int] = field(default_factory=list)  # permits under way after each decision
    rejected: int = 0  # messages and connections rejected, logged or summed up
    connections: int = 0
    refused_busy: int = 0  # connections closed to make room ("server busy")
    syncs: int = 0  # commits that synced the log (set when the run ends)


class Ready:
    """The robots connected and not silent, asked one at a time (no set is built)."""

    def __init__(self, sessions: dict[int, Session], silent: set[int]) -> None:
        self.sessions, self.silent = sessions, silent

    def __contains__(self, rid: object) -> bool:
        return rid in self.sessions and rid not in self.silent
