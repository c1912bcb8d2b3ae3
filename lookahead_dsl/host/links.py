"""One robot connection, whatever carries it: JSON lines over TCP, or EV3 mailboxes.

A link reads one protocol message at a time (:meth:`receive`: a message,
``None`` for a type the host ignores, :class:`ProtocolError` for a bad
line, :class:`LinkClosed` at the end) and sends without waiting
(:meth:`send`).  Memory per link is bounded: the stream reader holds at most
a few protocol lines, and a peer that does not read what it is sent is cut
off once ``MAX_UNSENT`` bytes pile up.
"""

from __future__ import annotations

import asyncio
import time
from typing import Any, Callable, Protocol

from . import protocol
from .mailbox import FrameReader, decode_frame, decode_text, encode_frame, encode_text
from .protocol import MAX_LINE, HostMessage, ProtocolError

MAX_UNSENT = 64 * 1024
MAILBOX_GAP_S = 0.25  # the host sends a robot at most one mailbox message per 250 ms


class LinkClosed(Exception):
    """The peer has gone (end of stream, reset, or cut off by the host)."""


class Link(Protocol):
    """A connection as the server uses it (:class:`LineLink` and
    :class:`MailboxLink` are two): ``peer`` for the log, ``closed`` once it
    is closed or cut off, ``last_tx`` the monotonic time of the last send,
    ``on_sent`` (when set) told the time of each send."""

    on_sent: Callable[[float], None] | None

    @property
    def peer(self) -> str: ...

    @property
    def closed(self) -> bool: ...

    @property
    def last_tx(self) -> float: ...

    async def receive(self) -> dict[str, Any] | None:
        """The next message (``None``: a type the host ignores); raises
        :class:`ProtocolError` for a bad line, :class:`LinkClosed` at the end."""
        ...

    def send(self, msg: HostMessage) -> None:
        """Queue ``msg`` without waiting."""
        ...

    def close(self) -> None:
        """Close once what was sent has gone out."""
        ...


class LineLink:
    """JSON lines over a stream (TCP)."""

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        self.reader = reader
        self.writer = writer
        self.last_tx = time.monotonic()
        self.on_sent: Callable[[float], None] | None = None  # told the time of each send
        peer = writer.get_extra_info("peername")
        self.peer = f"{peer[0]}:{peer[1]}" if isinstance(peer, tuple) and len(peer) >= 2 else str(peer)
        self.closed = False

    async def receive(self) -> dict[str, Any] | None:
        try:
            line = await self.reader.readuntil(b"\n")
        except asyncio.LimitOverrunError:
            raise ProtocolError("line too long") from None
        except (asyncio.IncompleteReadError, ConnectionError, OSError):
            raise LinkClosed() from None
        return protocol.decode_line(line)

    def send(self, msg: HostMessage) -> None:
        self._write(protocol.encode(msg))

    def _write(self, data: bytes) -> None:
        if self.closed or self.writer.is_closing():
            return
        if self.writer.transport.get_write_buffer_size() > MAX_UNSENT:
            self.abort()
            return
        self.writer.write(data)
        self._sent()

    def _sent(self) -> None:
        self.last_tx = time.monotonic()
        if self.on_sent is not None:
            self.on_sent(self.last_tx)

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.writer.close()

    def abort(self) -> None:
        self.closed = True
        self.writer.transport.abort()


class MailboxLink(LineLink):
    """EV3 text mailboxes over a stream (RFCOMM, or a loopback stand-in in tests).

    Every message sent carries the counter ``n``; messages go out at most one
    per :data:`MAILBOX_GAP_S`, so that the robot's one-value mailbox never
    loses one.  The mailbox name is ``robot<k>`` once the robot is known.
    """

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        super().__init__(reader, writer)
        self.frames = FrameReader()
        self.pending: list[bytes] = []
        self.name: str | None = None
        self.n_out = 0
        self.queue: asyncio.Queue[HostMessage] = asyncio.Queue(maxsize=64)
        self.pump = asyncio.get_running_loop().create_task(self._pump())

    async def receive(self) -> dict[str, Any] | None:
        while not self.pending:
            try:
                data = await self.reader.read(MAX_LINE)
            except (ConnectionError, OSError):
                raise LinkClosed() from None
            if not data:
                raise LinkClosed()
            self.pending.extend(self.frames.feed(data))
        name, payload = decode_frame(self.pending.pop(0))
        if self.name is None:
            self.name = name
        elif name != self.name:
            raise ProtocolError(f"mailbox {name}, expected {self.name}")
        return decode_text(payload)

    def send(self, msg: HostMessage) -> None:
        if self.closed:
            return
        if msg.get("type") == "heartbeat" and not self.queue.empty():
            return  # a message is already on its way: that is sign of life enough
        try:
            self.queue.put_nowait(msg)
        except asyncio.QueueFull:
            self.abort()
        self._sent()

    async def _pump(self) -> None:
        while True:
            msg = await self.queue.get()
            self.n_out += 1
            self._write(encode_frame(self.name or "robot", encode_text(dict(msg, n=self.n_out))))
            await asyncio.sleep(MAILBOX_GAP_S)

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True

        async def _drain_then_close() -> None:
            deadline = time.monotonic() + 2.0
            while not self.queue.empty() and time.monotonic() < deadline:
                await asyncio.sleep(0.05)
            self.pump.cancel()
            self.writer.close()

        asyncio.get_running_loop().create_task(_drain_then_close())

    def abort(self) -> None:
        self.pump.cancel()
        super().abort()

    def _write(self, data: bytes) -> None:
        if self.writer.is_closing():
            return
        if self.writer.transport.get_write_buffer_size() > MAX_UNSENT:
            self.pump.cancel()
            self.writer.transport.abort()
            return
        self.writer.write(data)
