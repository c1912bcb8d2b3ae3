"""The host: a permit server that runs the online supervisor for real robots.

- :mod:`.protocol`: the messages of docs/protocol.md, decoded and checked;
- :mod:`.mailbox`: the EV3 mailbox byte layout and the RFCOMM listener;
- :mod:`.fleet`: the robots' states and which moves to permit now;
- :mod:`.journal`: the run log: hash-chained records, group commits, verified reading;
- :mod:`.outbox`: what the server sends, held until the records it depends on are durable;
- :mod:`.links`, :mod:`.server` and :mod:`.rejections`: connections, heartbeats, faults;
- :mod:`.view`: the live page;
- :mod:`.run`: a whole run, fresh or resumed (:func:`serve`).
"""

from .fleet import Fleet, Permit
from .journal import Journal, Record, read_journal
from .run import ServeResult, serve
from .server import PermitServer, ServerOptions

__all__ = [
    "Fleet",
    "Journal",
    "Permit",
    "PermitServer",
    "Record",
    "ServeResult",
    "ServerOptions",
    "read_journal",
    "serve",
]
