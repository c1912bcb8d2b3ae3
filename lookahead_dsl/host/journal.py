"""The run log: one :class:`Record` per line, chained by hashes, appended in batches.

Every line is a JSON object ``{"i": N, "kind": K, <the kind's fields>, "h": H}``:
``i`` is the line number (1 for the ``start`` record), and ``H`` the first
32 hex digits of ``blake2b(H_prev + body)``, where ``body`` is the line's own
bytes without ``, "h": ...`` and ``H_prev`` the previous line's hash (empty for
line 1).  A change to any record, the last one included, and a deleted,
duplicated or swapped line break the chain; :func:`read_journal` finds them
and says which line.  The ``start`` record carries the format version
(:data:`FORMAT`) and the spec's hash (:func:`spec_hash`).

Writing (:class:`Journal`): :meth:`Journal.append` encodes a record into a
pending batch; :meth:`Journal.commit` writes the batch with one ``write`` and,
when it holds a record that changes the run (:data:`DURABLE`), one ``fsync``.
The server sends nothing that depends on a record before the commit that
carries it (a group commit: several records per ``fsync``).  The ``end``
record is the last one: nothing is appended after it.  The first
failed write or sync ends the journal: it raises :class:`JournalFailed` and
never writes again, so the file stays a log that ``--resume`` reads (a last
line without its newline, torn by the failure or a crash, is dropped).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Iterator, Mapping

if TYPE_CHECKING:
    from ..semantics.model import Model

FORMAT = 1
HASH_HEX = 32
MAX_RECORD = 64 * 1024  # bytes per line, far above what the host writes

DURABLE = frozenset({"start", "permit", "ack", "done", "fault", "silent", "remove", "change", "end"})

# The fields of each kind and their types ("?" after a type: the field may be absent).
KINDS: dict[str, dict[str, str]] = {
    "start": {"format": "int", "spec": "str", "spec_hash": "str", "robots": "ints", "settings": "object"},
    "permit": {"robot": "int", "seq": "int", "event": "int", "dir": "str", "from": "int", "to": "int"},
    "ack": {"robot": "int", "seq": "int"},
    "done": {"robot": "int", "seq": "int", "cell": "int", "event": "int", "count": "int"},
    "fault": {"robot": "int", "seq": "int", "reason": "str"},
    "silent": {"robot": "int", "cell": "int", "then": "str"},
    "remove": {"robot": "int", "cells": "ints"},
    "change": {"count": "int"},
    "end": {"outcome": "str", "events": "int", "reason": "str?"},
    "hello": {"robot": "int", "cell": "int", "last_seq": "int", "moving": "bool"},
    "disconnect": {"robot": "int", "why": "str?"},
    "rejected": {"robot": "int|null", "reason": "str", "peer": "str", "claimed": "int?"},
    "rejections": {"robot": "int|null", "peer": "str", "counts": "counts", "seconds": "number"},
    "resume": {"events": "int"},
}


class RecordError(ValueError):
    """A record that breaks the log format; ``field`` names the field at fault."""

    def __init__(self, message: str, field_name: str | None = None) -> None:
        super().__init__(message)
        self.field = field_name


@dataclass(frozen=True)
class Record:
    """One record of the run log: its kind, its fields, and (once in a log) its
    line number and chain hash.  ``rec["robot"]`` reads a field."""

    kind: str
    fields: Mapping[str, Any] = field(default_factory=dict)
    index: int = 0
    chain: str = ""

    @classmethod
    def make(cls, kind: str, **fields: Any) -> Record:
        """A new record (not yet in a log); its fields are checked against :data:`KINDS`."""
        check_fields(kind, fields)
        return cls(kind, dict(sorted(fields.items())))

    def __getitem__(self, name: str) -> Any:
        return self.fields[name]

    def get(self, name: str, default: Any = None) -> Any:
        return self.fields.get(name, default)

    @property
    def durable(self) -> bool:
        """A record that changes the run: synced before anything depends on it."""
        return self.kind in DURABLE

    def body(self, index: int) -> bytes:
        """The line's bytes without the hash (what the hash covers)."""
        text = json.dumps({"i": index, "kind": self.kind, **self.fields}, ensure_ascii=True, allow_nan=False)
        return text.encode("ascii")

    def line(self, index: int, prev: str) -> tuple[bytes, str]:
        """(the line with its newline, its hash) at ``index`` after hash ``prev``."""
        body = self.body(index)
        h = chain_hash(prev, body)
        return body[:-1] + f', "h": "{h}"}}\n'.encode("ascii"), h


def chain_hash(prev: str, body: bytes) -> str:
    return hashlib.blake2b(prev.encode("ascii") + body, digest_size=HASH_HEX // 2).hexdigest()


_TYPES = {
    "int": lambda v: type(v) is int,
    "bool": lambda v: type(v) is bool,
    "str": lambda v: isinstance(v, str),
    "number": lambda v: type(v) in (int, float),
    "int|null": lambda v: v is None or type(v) is int,
    "ints": lambda v: isinstance(v, list) and all(type(x) is int for x in v),
    "object": lambda v: isinstance(v, dict),
    "counts": lambda v: isinstance(v, dict) and all(type(x) is int for x in v.values()),
}


def check_fields(kind: str, fields: Mapping[str, Any]) -> None:
    """:class:`RecordError` unless ``fields`` are exactly those of ``kind``, well typed."""
    schema = KINDS.get(kind)
    if schema is None:
        raise RecordError(f"unknown record kind `{kind}`", "kind")
    for name, want in schema.items():
        optional = want.endswith("?")
        if name not in fields:
            if optional:
                continue
            raise RecordError(f"a `{kind}` record without `{name}`", None)
        if not _TYPES[want.rstrip("?")](fields[name]):
            raise RecordError(f"`{name}` of a `{kind}` record is not of type {want.rstrip('?')}", name)
    extra = sorted(set(fields) - set(schema))
    if extra:
        raise RecordError(f"a `{kind}` record with an unknown field `{extra[0]}`", extra[0])


# -- the spec's hash ----------------------------------------------------------------


def spec_hash(model: Model) -> str:
    """A hash of what the spec means: every compared field of the model but its
    ``host`` block (where and how to serve) and its file name; positions and
    comments do not count."""
    return hashlib.sha256(json.dumps(_canonical(model, top=True), sort_keys=True).encode()).hexdigest()


def _canonical(value: object, top: bool = False) -> object:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        skip = {"file", "host"} if top else set()
        return {
            f.name: _canonical(getattr(value, f.name))
            for f in dataclasses.fields(value)
            if f.compare and f.name not in skip
        }
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, (set, frozenset)):
        return sorted((_canonical(v) for v in value), key=lambda v: json.dumps(v, sort_keys=True))
    if isinstance(value, dict):
        return sorted(
            [[_canonical(k), _canonical(v)] for k, v in value.items()], key=lambda kv: json.dumps(kv, sort_keys=True)
        )
    return value


# -- writing ------------------------------------------------------------------------


class JournalFailed(OSError):
    """The log could not be written; nothing more is written to it."""


class Journal:
    """An append-only run log, committed in batches.  ``path`` None: in memory only.

    ``fresh`` False continues the log at ``path`` after its verified records
    (``after``: the last of them), cutting a torn last line first."""

    def __init__(
        self,
        path: str | os.PathLike | None,
        fresh: bool = True,
        after: Record | None = None,
        writer: Callable[[int, memoryview], int] = os.write,
    ) -> None:
        self.path = Path(path) if path is not None else None
        self.records = after.index if after is not None else 0
        self.last_hash = after.chain if after is not None else ""
        self.failed: OSError | None = None
        self.ended = False  # the end record is the last one
        self.bytes_written = 0
        self._pending: list[bytes] = []
        self._pending_durable = False
        self._write = writer
        self._fd: int | None = None
        if self.path is not None:
            if fresh and self.path.exists():
                self.path.unlink()
            self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
            if not fresh:
                self._cut_torn_tail()

    def _cut_torn_tail(self) -> None:
        """Cut a last line without newline (a crash mid-write) so appends stay whole."""
        assert self.path is not None
        data = self.path.read_bytes()
        keep = data.rfind(b"\n") + 1
        if keep != len(data):
            os.truncate(self.path, keep)

    def adopt(self, data: bytes, last: Record) -> None:
        """Begin a fresh log with the verified lines ``data`` of another (``last``:
        the last of them), so that the new log alone replays the whole run."""
        self._pending.append(data)
        self._pending_durable = True
        self.records, self.last_hash = last.index, last.chain

    def append(self, rec: Record) -> Record:
        """Add ``rec`` to the batch; returns it with its index and hash.  After a
        failure, or after the ``end`` record, nothing is added."""
        if self.failed is not None or self.ended:
            return rec
        self.ended = rec.kind == "end"
        line, h = rec.line(self.records + 1, self.last_hash)
        self.records += 1
        self.last_hash = h
        self._pending.append(line)
        self._pending_durable |= rec.durable
        return Record(rec.kind, rec.fields, self.records, h)

    @property
    def unsynced(self) -> bool:
        """A record that changes the run waits in the batch: nothing that depends
        on it may leave before :meth:`commit`."""
        return self._pending_durable

    def commit(self) -> None:
        """Write the batch (and sync it if it changes the run); :class:`JournalFailed`
        on the first failure, after which the journal writes nothing more."""
        if self.failed is not None:
            raise JournalFailed(self.failed.errno, self.failed.strerror, str(self.path))
        data, durable = b"".join(self._pending), self._pending_durable
        self._pending, self._pending_durable = [], False
        if self._fd is None or not data:
            return
        try:
            view = memoryview(data)
            while view:
                n = self._write(self._fd, view)
                view = view[n:]
                self.bytes_written += n
            if durable:
                os.fsync(self._fd)
        except OSError as exc:
            self.failed = exc
            raise JournalFailed(exc.errno, exc.strerror or str(exc), str(self.path)) from None

    def close(self) -> None:
        """Commit what is pending (unless failed: see :attr:`failed`) and close the file."""
        try:
            if self.failed is None:
                self.commit()
        except JournalFailed:
            pass  # kept in self.failed
        finally:
            if self._fd is not None:
                os.close(self._fd)
                self._fd = None


# -- reading ------------------------------------------------------------------------


class LogDamage(Exception):
    """A line of the log that cannot be trusted: ``line`` (1-based), ``col`` (1-based)
    and what is wrong; ``unversioned`` when the log predates the format."""

    def __init__(self, line: int, col: int, message: str, unversioned: bool = False) -> None:
        super().__init__(message)
        self.line, self.col, self.message, self.unversioned = line, col, message, unversioned


_HASH_TAIL = re.compile(rb', "h": "([0-9a-f]{%d})"\}$' % HASH_HEX)


def read_journal(path: str | os.PathLike) -> list[Record]:
    """Every record of a run log, verified; :class:`LogDamage` at the first line
    that is not what the host wrote.  Only a torn last line (no newline) is dropped."""
    return list(iter_journal(Path(path).read_bytes()))


def iter_journal(data: bytes) -> Iterator[Record]:
    lines = data.split(b"\n")
    whole = lines[:-1]  # the last piece has no newline: empty, or torn by a crash
    prev, ended = "", 0
    for number, raw in enumerate(whole, start=1):
        rec = parse_line(raw, number, prev)
        if ended:
            raise LogDamage(number, 1, f"the run ended on line {ended}, but the log goes on")
        if rec.kind == "end":
            ended = number
        prev = rec.chain
        yield rec


def parse_line(raw: bytes, number: int, prev: str) -> Record:
    """The record on line ``number`` (its bytes without the newline) after hash ``prev``."""
    if number == 1:
        _check_version(raw)
    if len(raw) > MAX_RECORD:
        raise LogDamage(number, 1, f"a line of {len(raw):,} bytes (records are at most {MAX_RECORD:,})")
    tail = _HASH_TAIL.search(raw)
    if tail is None:
        raise LogDamage(number, 1, "not a record of the run log (no hash at its end)")
    body = raw[: tail.start()] + b"}"
    obj = _object(body, number)
    index = obj.get("i")
    if type(index) is not int or list(obj)[:2] != ["i", "kind"]:
        raise LogDamage(number, 1, "not a record of the run log (it does not begin with its index and kind)")
    if index != number:
        raise LogDamage(number, _col(raw, b'"i"'), _index_problem(index, number))
    h = tail.group(1).decode()
    if chain_hash(prev, body) != h:
        also = f" (or line {number - 1} was, and its hash made again)" if number > 1 else ""
        raise LogDamage(number, tail.start() + 9, f"the hash does not match: this record was changed{also}")
    kind = obj.pop("kind")
    del obj["i"]
    try:
        check_fields(kind if isinstance(kind, str) else repr(kind), obj)
    except RecordError as exc:
        raise LogDamage(number, _col(raw, f'"{exc.field}"'.encode()) if exc.field else 1, str(exc)) from None
    return Record(kind, obj, index, h)


def _index_problem(index: int, number: int) -> str:
    if index < number:
        return f"record {index} again on line {number}: a line is repeated or out of order"
    return f"record {index} on line {number}: {index - number} line(s) before it are missing or out of order"


def _check_version(raw: bytes) -> None:
    """The first line must be a start record of this format."""
    try:
        obj = json.loads(raw) if len(raw) <= MAX_RECORD else None
    except (ValueError, RecursionError):
        obj = None
    if isinstance(obj, dict) and obj.get("kind") == "start" and "format" not in obj:
        raise LogDamage(
            1, 1, "the log predates the run log format (its start record has no format version)", unversioned=True
        )
    if isinstance(obj, dict) and obj.get("kind") == "start" and obj.get("format") != FORMAT:
        raise LogDamage(
            1,
            _col(raw, b'"format"'),
            f"run log format {obj.get('format')!r}; this host reads format {FORMAT}",
            unversioned=True,
        )
    if not isinstance(obj, dict) or obj.get("kind") != "start":
        raise LogDamage(1, 1, "the first line is not the start record of a run log")


def _object(body: bytes, number: int) -> dict[str, Any]:
    try:
        obj = json.loads(body)
    except RecursionError:
        raise LogDamage(number, 1, "not a record of the run log (nested too deep)") from None
    except ValueError as exc:
        col = getattr(exc, "colno", 1)
        raise LogDamage(number, col, "not a record of the run log (not JSON)") from None
    if not isinstance(obj, dict):
        raise LogDamage(number, 1, "not a record of the run log (not a JSON object)")
    return obj


def _col(raw: bytes, needle: bytes) -> int:
    at = raw.find(needle)
    return at + 1 if at >= 0 else 1
