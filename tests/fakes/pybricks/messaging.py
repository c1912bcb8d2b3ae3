"""Fake pybricks.messaging: EV3 mailboxes over a loopback TCP socket.

The bytes on the socket are real EV3 mailbox messages (u16 length, u16
counter, 0x81 0x9E, u8 name length, name + NUL, u16 payload length,
payload; little-endian), so a test host can check the framing.
``connect(brick)`` ignores the address and uses FAKE_EV3's ``bt_port``.
"""

import socket as _socket
import struct as _struct
import threading as _threading

from . import _sim

_SYSTEM_COMMAND_NO_REPLY = 0x81
_WRITEMAILBOX = 0x9E


def _frame(name, payload):
    name_bytes = name.encode() + b"\0"
    body = _struct.pack("<HBBB", 1, _SYSTEM_COMMAND_NO_REPLY, _WRITEMAILBOX, len(name_bytes))
    body += name_bytes + _struct.pack("<H", len(payload)) + payload
    return _struct.pack("<H", len(body)) + body


class Mailbox:
    def __init__(self, name, connection, encode=None, decode=None):
        self.name = name
        self._connection = connection
        self._encode = encode or (lambda value: value)
        self._decode = decode or (lambda payload: payload)

    def read(self):
        data = self._connection._mailboxes.get(self.name)
        return None if data is None else self._decode(data)

    def send(self, value, brick=None):
        self._connection._send(_frame(self.name, self._encode(value)))


class TextMailbox(Mailbox):
    def __init__(self, name, connection):
        super().__init__(name, connection, lambda v: f"{v}\0".encode(), lambda p: p.decode().strip("\0"))


class BluetoothMailboxClient:
    def __init__(self):
        self._mailboxes = {}
        self._sock = None

    def __enter__(self):
        return self

    def __exit__(self, type, value, traceback):
        self.close()

    def connect(self, brick):
        port = _sim.world().cfg["bt_port"]
        sock = _socket.create_connection(("127.0.0.1", port))
        self._sock = sock
        _threading.Thread(target=self._reader, args=(sock,), daemon=True).start()

    def _reader(self, sock):
        stream = sock.makefile("rb")
        try:
            while True:
                head = stream.read(2)
                if len(head) < 2:
                    return
                (size,) = _struct.unpack("<H", head)
                buf = stream.read(size)
                name_size = buf[4]
                name = buf[5 : 5 + name_size].decode().strip("\0")
                (data_size,) = _struct.unpack("<H", buf[5 + name_size : 7 + name_size])
                self._mailboxes[name] = buf[7 + name_size : 7 + name_size + data_size]
        except (OSError, ValueError):
            return

    def _send(self, data):
        if self._sock is None:
            raise OSError("not connected")
        self._sock.sendall(data)

    def close(self):
        if self._sock is not None:
            self._sock.close()
            self._sock = None
