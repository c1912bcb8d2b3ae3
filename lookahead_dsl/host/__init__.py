"""The host: a permit server that runs the online supervisor for real robots.

- :mod:`.protocol`: the messages of docs/protocol.md, decoded and checked;
- :mod:`.mailbox`: the EV3 mailbox byte layout and the RFCOMM listener;
- :mod:`.fleet`: the robots' states and which moves to permit now;
- :mod:`.journal`: the run log, flushed before anything takes effect;
- :mod:`.links` and :mod:`.server`: connections, heartbeats, faults;
- :mod:`.view`: the live page;
- :mod:`.run`: a whole run, fresh or resumed (:func:`serve`).
"""

from .fleet import Fleet, Permit
from .journal import Journal, read_journal
from .run import ServeResult, serve
from .server import PermitServer, ServerOptions

__all__ = ["Fleet", "Journal", "Permit", "PermitServer", "ServeResult", "ServerOptions",
           "read_journal", "serve"]
