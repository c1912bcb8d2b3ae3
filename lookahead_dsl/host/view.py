"""The live view: a small page and its JSON, served by the permit server's process.

``GET /`` is a self-contained page (``view.html``: no external resources)
that polls ``GET /state.json`` and draws the grid, the racks, obstacles and
the robots where the fired events put them (a cell a robot is moving into is
outlined).  The HTTP handling is minimal and bounded: one request per
connection, headers capped at 8 KiB, :data:`HEADER_S` seconds to send them,
and at most :data:`MAX_VIEWERS` connections at once (more wait to be
accepted), so a flood of viewers cannot take the file descriptors the
robots' connections need.
"""

from __future__ import annotations

import asyncio
import json
import socket
from importlib import resources
from typing import Callable, Mapping

MAX_REQUEST = 8192
MAX_VIEWERS = 16
HEADER_S = 2.0


def page() -> bytes:
    """The page's HTML."""
    return resources.files(__package__).joinpath("view.html").read_bytes()


class LiveView:
    """Serves the page and ``state.json`` (from ``snapshot()``) on ``host:port``.

    It accepts a connection only while fewer than :data:`MAX_VIEWERS` are being
    served; the others wait in the listening socket's backlog (as long again),
    so the view never holds more descriptors than that, whatever arrives."""

    def __init__(self, snapshot: Callable[[], Mapping[str, object]], host: str = "127.0.0.1", port: int = 0) -> None:
        self.snapshot = snapshot
        self.host = host
        self.port = port
        self._sock: socket.socket | None = None
        self._acceptor: asyncio.Task | None = None
        self._room = asyncio.Event()
        self._page = page()
        self.open = 0  # connections being served
        self.served = 0

    async def start(self) -> int:
        family = socket.getaddrinfo(self.host, self.port, type=socket.SOCK_STREAM)[0][0]
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((self.host, self.port))
        except OSError as exc:
            sock.close()
            raise OSError(
                exc.errno,
                f"error while attempting to bind on address "
                f"{(self.host, self.port)!r}: {(exc.strerror or str(exc)).lower()}",
            ) from None
        sock.listen(MAX_VIEWERS)
        sock.setblocking(False)
        self._sock, self.port = sock, sock.getsockname()[1]
        self._room.set()
        self._acceptor = asyncio.get_running_loop().create_task(self._accept())
        return self.port

    async def close(self) -> None:
        if self._acceptor is not None:
            self._acceptor.cancel()
        if self._sock is not None:
            self._sock.close()

    async def _accept(self) -> None:
        loop = asyncio.get_running_loop()
        assert self._sock is not None
        while True:
            await self._room.wait()
            conn, _ = await loop.sock_accept(self._sock)
            self.open += 1
            if self.open >= MAX_VIEWERS:
                self._room.clear()
            loop.create_task(self._handle(conn))

    async def _handle(self, conn: socket.socket) -> None:
        try:
            reader, writer = await asyncio.open_connection(sock=conn, limit=MAX_REQUEST)
            await self._answer(reader, writer)
            self.served += 1
            try:  # the descriptor is free only once the reply has gone
                await asyncio.wait_for(writer.wait_closed(), HEADER_S)
            except (TimeoutError, ConnectionError):
                writer.transport.abort()
        except OSError:
            conn.close()
        finally:
            self.open -= 1
            self._room.set()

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
        except (TimeoutError, asyncio.IncompleteReadError, asyncio.LimitOverrunError, ConnectionError):
            pass
        finally:
            writer.close()

    @staticmethod
    def _reply(writer: asyncio.StreamWriter, status: int, kind: str, body: bytes) -> None:
        reason = {200: "OK", 404: "Not Found", 405: "Method Not Allowed"}[status]
        writer.write(
            f"HTTP/1.1 {status} {reason}\r\nContent-Type: {kind}\r\n"
            f"Content-Length: {len(body)}\r\nCache-Control: no-store\r\n"
            "Connection: close\r\n\r\n".encode()
            + body
        )
