"""EV3 mailbox messages (docs/protocol.md §7): the byte layout and the RFCOMM listener.

A frame is ``u16 length, u16 counter, 0x81, 0x9E, u8 name_len, name NUL,
u16 payload_len, payload``, little-endian, where ``length`` counts the bytes
after itself.  A protocol message travels as a text mailbox value: its JSON
(no newline) followed by one NUL byte.  :class:`FrameReader` cuts frames out
of a byte stream with a bounded buffer.

RFCOMM itself (:func:`rfcomm_listener`) needs ``socket.AF_BLUETOOTH`` and a
paired adapter; it cannot be exercised on a machine without Bluetooth, so
only the byte encoding is tested.
"""

from __future__ import annotations

import json
import socket
import struct
from typing import Any, Mapping

from .protocol import MAX_LINE, ProtocolError, check_message, parse_json

SYSTEM_COMMAND_NO_REPLY = 0x81
WRITE_MAILBOX = 0x9E
RFCOMM_CHANNEL = 1
# The largest frame a robot may send: a full protocol line plus the layout.
MAX_FRAME = MAX_LINE + 2 + 4 + 1 + 256 + 2


def encode_frame(name: str, payload: bytes, counter: int = 1) -> bytes:
    """One mailbox message: ``name`` (without its NUL) and ``payload``."""
    raw_name = name.encode("ascii") + b"\0"
    if len(raw_name) > 255:
        raise ValueError("mailbox name too long")
    body = struct.pack("<HBBB", counter & 0xFFFF, SYSTEM_COMMAND_NO_REPLY, WRITE_MAILBOX, len(raw_name))
    body += raw_name + struct.pack("<H", len(payload)) + payload
    return struct.pack("<H", len(body)) + body


def decode_frame(frame: bytes) -> tuple[str, bytes]:
    """(mailbox name, payload) of one frame (its length field included)."""
    if len(frame) < 2 + 5 + 2:
        raise ProtocolError("short mailbox frame")
    (length,) = struct.unpack_from("<H", frame, 0)
    if length != len(frame) - 2:
        raise ProtocolError("mailbox frame length mismatch")
    _counter, kind, command, name_len = struct.unpack_from("<HBBB", frame, 2)
    if (kind, command) != (SYSTEM_COMMAND_NO_REPLY, WRITE_MAILBOX):
        raise ProtocolError("not a mailbox write")
    end = 7 + name_len
    if name_len < 1 or end + 2 > len(frame) or frame[end - 1] != 0:
        raise ProtocolError("bad mailbox name")
    (payload_len,) = struct.unpack_from("<H", frame, end)
    if end + 2 + payload_len != len(frame):
        raise ProtocolError("mailbox payload length mismatch")
    try:
        name = frame[7 : end - 1].decode("ascii")
    except UnicodeDecodeError:
        raise ProtocolError("bad mailbox name") from None
    return name, frame[end + 2 :]


def encode_text(msg: Mapping[str, object]) -> bytes:
    """A protocol message as a text-mailbox payload (JSON, then NUL)."""
    data = json.dumps(msg, separators=(", ", ": ")).encode("utf-8")
    if len(data) > MAX_LINE:
        raise ValueError("message longer than a protocol line")
    return data + b"\0"


def decode_text(payload: bytes) -> dict[str, Any] | None:
    """The robot message in a text-mailbox payload (None: a type not for the host)."""
    if not payload.endswith(b"\0"):
        raise ProtocolError("mailbox text without NUL")
    data = payload[:-1]
    if len(data) > MAX_LINE:
        raise ProtocolError("line too long")
    return check_message(parse_json(data))


class FrameReader:
    """Frames out of a byte stream; the buffer never holds more than one frame."""

    def __init__(self) -> None:
        self.buffer = bytearray()

    def feed(self, data: bytes) -> list[bytes]:
        """Append ``data``; the complete frames, in order."""
        self.buffer += data
        frames = []
        while len(self.buffer) >= 2:
            (length,) = struct.unpack_from("<H", self.buffer, 0)
            if length + 2 > MAX_FRAME:
                self.buffer.clear()
                raise ProtocolError("mailbox frame too long")
            if len(self.buffer) < length + 2:
                break
            frames.append(bytes(self.buffer[: length + 2]))
            del self.buffer[: length + 2]
        return frames


def bluetooth_available() -> bool:
    """True when this Python can open RFCOMM sockets."""
    return hasattr(socket, "AF_BLUETOOTH") and hasattr(socket, "BTPROTO_RFCOMM")


def rfcomm_listener(address: str, channel: int = RFCOMM_CHANNEL) -> socket.socket:
    """A listening RFCOMM socket on the adapter ``address`` (untestable here)."""
    if not bluetooth_available():
        raise OSError("this Python has no AF_BLUETOOTH (RFCOMM) sockets")
    sock = socket.socket(
        socket.AF_BLUETOOTH,  # type: ignore[attr-defined,unused-ignore]  # not in macOS's stubs
        socket.SOCK_STREAM,
        socket.BTPROTO_RFCOMM,  # type: ignore[attr-defined,unused-ignore]  # not in macOS's stubs
    )
    sock.bind((address, channel))
    sock.listen(8)
    sock.setblocking(False)
    return sock
