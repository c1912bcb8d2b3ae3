"""The live view: a small page and its JSON, served by the permit server's process.

``GET /`` is a self-contained page (``view.html``: no external resources)
that polls ``GET /state.json`` and draws the grid, the racks, obstacles and
the robots where the fired events put them (a cell a robot is moving into is
outlined).  The HTTP handling is minimal and bounded: one request per
connection, headers capped at 8 KiB, :data:`HEADER_S` seconds to send them,
and at most :data:`MAX_VIEWERS` connections at once (more are answered 503
and closed at once), so a flood of viewers cannot take the file descriptors
the robots' connections need.
"""

from __future__ import annotations

import asyncio
import json
from importlib import resources
from typing import Any, Callable

MAX_REQUEST = 8192
MAX_VIEWERS = 16
HEADER_S = 2.0


def page() -> bytes:
    """The page's HTML."""
    return resources.files(__package__).joinpath("view.html").read_bytes()


class LiveView:
    """Serves the page and ``state.json`` (from ``snapshot()``) on ``host:port``."""

    def __init__(self, snapshot: Callable[[], dict[str, Any]], host: str = "127.0.0.1",
                 port: int = 0) -> None:
        self.snapshot = snapshot
        self.host = host
        self.port = port
        self._server: asyncio.AbstractServer | None = None
        self._page = page()
        self.open = 0  # connections being served
        self.refused = 0

    async def start(self) -> int:
        self._server = await asyncio.start_server(self._handle, self.host, self.port,
                                                  limit=MAX_REQUEST)
        self.port = self._server.sockets[0].getsockname()[1]
        return self.port

    async def close(self) -> None:
        if self._server is not None:
            self._server.close()

    async def _handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        if self.open >= MAX_VIEWERS:
            self.refused += 1
            self._reply(writer, 503, "text/plain", b"too many viewers\n")
            writer.close()
            return
        self.open += 1
        try:
            await self._answer(reader, writer)
        finally:
            self.open -= 1

    async def _answer(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            head = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), HEADER_S)
            parts = head.split(b"\r\n", 1)[0].split()
            path = parts[1].decode("ascii", "replace").split("?")[0] if len(parts) >= 2 else ""
            if len(parts) < 2 or parts[0] != b"GET":
                self._reply(writer, 405, "text/plain", b"only GET\n")
            elif path in ("/", "/index.html"):
                self._reply(writer, 200, "text/html; charset=utf-8", self._page)
            elif path == "/state.json":
                body = json.dumps(self.snapshot(), sort_keys=True).encode()
                self._reply(writer, 200, "application/json", body)
            else:
                self._reply(writer, 404, "text/plain", b"not found\n")
        except (asyncio.TimeoutError, asyncio.IncompleteReadError, asyncio.LimitOverrunError,
                ConnectionError):
            pass
        finally:
            writer.close()

    @staticmethod
    def _reply(writer: asyncio.StreamWriter, status: int, kind: str, body: bytes) -> None:
        reason = {200: "OK", 404: "Not Found", 405: "Method Not Allowed", 503: "Service Unavailable"}[status]
        writer.write(f"HTTP/1.1 {status} {reason}\r\nContent-Type: {kind}\r\n"
                     f"Content-Length: {len(body)}\r\nCache-Control: no-store\r\n"
                     "Connection: close\r\n\r\n".encode() + body)
