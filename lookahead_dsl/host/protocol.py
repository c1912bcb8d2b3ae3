"""The permit protocol's messages (docs/protocol.md): decoding, checking, encoding.

A robot's line is decoded by :func:`decode_line`; a line that is not a JSON
object with a string ``type``, is too long, or lacks a required field of the
right type raises :class:`ProtocolError` (the server answers ``error`` and
closes).  Messages whose ``type`` the host does not expect from a robot come
back as ``None`` (ignored, as the protocol says).  Host messages are built by
the small constructors below and encoded by :func:`encode`.
"""

from __future__ import annotations

import json
from typing import Any, Literal, Mapping, TypedDict

from ..semantics.options import DIRECTIONS

MAX_LINE = 4096  # bytes, the newline included
MAX_REASON = 200  # characters of a reason the host keeps (logs, sends back)

# Required fields of each robot-to-host message and their kinds.
ROBOT_MESSAGES: dict[str, dict[str, str]] = {
    "hello": {"robot": "int", "token": "str", "cell": "int", "heading": "dir", "last_seq": "int", "moving": "bool"},
    "ack": {"seq": "int"},
    "done": {"seq": "int", "cell": "int"},
    "fault": {"seq": "int", "reason": "str"},
    "heartbeat": {},
}


# The host's messages (docs/protocol.md), as its constructors below build them.


class WelcomeMessage(TypedDict):
    type: Literal["welcome"]
    robot: int
    seq: int
    cell: int
    heading: str
    last_seq: int


# "from" is a keyword, so this one is spelt functionally.
PermitMessage = TypedDict(
    "PermitMessage",
    {"type": Literal["permit"], "seq": int, "event": int, "dir": str, "from": int, "to": int},
)


class StopMessage(TypedDict):
    type: Literal["stop"]


class ResumeMessage(TypedDict):
    type: Literal["resume"]
    seq: int


class HeartbeatMessage(TypedDict):
    type: Literal["heartbeat"]


class ErrorMessage(TypedDict):
    type: Literal["error"]
    reason: str


HostMessage = WelcomeMessage | PermitMessage | StopMessage | ResumeMessage | HeartbeatMessage | ErrorMessage


class ProtocolError(Exception):
    """A line the protocol forbids; ``reason`` goes into the ``error`` reply."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def _is_kind(value: object, kind: str) -> bool:
    if kind == "int":
        return type(value) is int
    if kind == "bool":
        return type(value) is bool
    if kind == "str":
        return isinstance(value, str)
    return value in DIRECTIONS


def check_message(msg: object) -> dict[str, Any] | None:
    """``msg`` if it is a valid robot message, None if its type is not one."""
    if not isinstance(msg, dict):
        raise ProtocolError("not a JSON object")
    kind = msg.get("type")
    if not isinstance(kind, str):
        raise ProtocolError("no type")
    fields = ROBOT_MESSAGES.get(kind)
    if fields is None:
        return None
    for name, want in fields.items():
        if name not in msg:
            raise ProtocolError(f"{kind}: missing {name}")
        if not _is_kind(msg[name], want):
            raise ProtocolError(f"{kind}: bad {name}")
    return msg


def decode_line(line: bytes) -> dict[str, Any] | None:
    """One robot message from one line (with or without its newline)."""
    if len(line) > MAX_LINE:
        raise ProtocolError("line too long")
    return check_message(parse_json(line.rstrip(b"\n").rstrip(b"\r")))


def parse_json(data: bytes) -> object:
    """The JSON value of ``data``; :class:`ProtocolError` when it is not UTF-8 JSON
    or nests deeper than the parser's stack (``[`` x 2,000 fits in a line)."""
    try:
        return json.loads(data.decode("utf-8"))
    except RecursionError:
        raise ProtocolError("nested too deep") from None
    except (UnicodeDecodeError, ValueError):
        raise ProtocolError("not JSON") from None


def encode(msg: Mapping[str, object]) -> bytes:
    """A host message as one JSON line."""
    data = (json.dumps(msg, separators=(", ", ": "), sort_keys=False) + "\n").encode("utf-8")
    if len(data) > MAX_LINE:
        raise ValueError("message longer than a protocol line")
    return data


def welcome(robot: int, seq: int, cell: int, heading: str, last_seq: int) -> WelcomeMessage:
    """``welcome``; ``cell``, ``heading``, ``last_seq`` are the host's record (§5)."""
    return {"type": "welcome", "robot": robot, "seq": seq, "cell": cell, "heading": heading, "last_seq": last_seq}


def permit(seq: int, event: int, direction: str, src: int, dst: int) -> PermitMessage:
    return {"type": "permit", "seq": seq, "event": event, "dir": direction, "from": src, "to": dst}


def stop() -> StopMessage:
    return {"type": "stop"}


def resume(seq: int) -> ResumeMessage:
    return {"type": "resume", "seq": seq}


def heartbeat() -> HeartbeatMessage:
    return {"type": "heartbeat"}


def error(reason: str) -> ErrorMessage:
    return {"type": "error", "reason": reason[:MAX_REASON]}
