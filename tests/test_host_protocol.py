"""The protocol's messages, the EV3 mailbox bytes and the run log, unit by unit.

RFCOMM itself cannot be tested on this machine (no Bluetooth adapter, and
the sandbox's Python may lack AF_BLUETOOTH): only the byte encoding is."""

from __future__ import annotations

import json
import socket

import pytest

from lookahead_dsl.host import protocol
from lookahead_dsl.host.journal import FORMAT, Journal, Record, RecordError, chain_hash, read_journal
from lookahead_dsl.host.mailbox import (
    MAX_FRAME,
    FrameReader,
    bluetooth_available,
    decode_frame,
    decode_text,
    encode_frame,
    encode_text,
    rfcomm_listener,
)
from lookahead_dsl.host.protocol import MAX_LINE, ProtocolError, decode_line

HELLO = {"type": "hello", "robot": 1, "token": "", "cell": 0, "heading": "south", "last_seq": 0, "moving": False}


def line(msg) -> bytes:
    return json.dumps(msg).encode() + b"\n"


def test_robot_messages_decode_with_unknown_fields_kept_and_crlf_accepted():
    assert decode_line(line(dict(HELLO, extra=[1]))) == dict(HELLO, extra=[1])
    assert decode_line(json.dumps({"type": "done", "seq": 3, "cell": 5}).encode() + b"\r\n")["cell"] == 5
    assert decode_line(line({"type": "heartbeat"})) == {"type": "heartbeat"}


def test_types_not_for_the_host_are_ignored():
    assert decode_line(line({"type": "permit", "seq": 1, "event": 15})) is None
    assert decode_line(line({"type": "future-thing"})) is None


@pytest.mark.parametrize(
    "raw,reason",
    [
        (b"not json\n", "not JSON"),
        (b"\xff\xfe\n", "not JSON"),
        (b"[1, 2]\n", "not a JSON object"),
        (b'{"robot": 1}\n', "no type"),
        (b'{"type": 7}\n', "no type"),
        (line({"type": "ack"}), "ack: missing seq"),
        (line({"type": "ack", "seq": "1"}), "ack: bad seq"),
        (line({"type": "ack", "seq": True}), "ack: bad seq"),
        (line({"type": "done", "seq": 1, "cell": 2.0}), "done: bad cell"),
        (line(dict(HELLO, heading="up")), "hello: bad heading"),
        (line(dict(HELLO, moving=0)), "hello: bad moving"),
        (b'{"type": "heartbeat", "pad": "' + b"x" * MAX_LINE + b'"}\n', "line too long"),
    ],
)
def test_malformed_lines_are_protocol_errors(raw, reason):
    with pytest.raises(ProtocolError) as exc:
        decode_line(raw)
    assert exc.value.reason == reason


def test_host_messages_fit_a_line_and_carry_their_type():
    for msg in (
        protocol.welcome(1, 4, 5, "west", 3),
        protocol.permit(4, 17, "west", 5, 4),
        protocol.stop(),
        protocol.resume(4),
        protocol.heartbeat(),
        protocol.error("bad token"),
    ):
        data = protocol.encode(msg)
        assert data.endswith(b"\n") and data.count(b"\n") == 1 and len(data) <= MAX_LINE
        assert json.loads(data)["type"] == msg["type"]
    assert json.loads(protocol.encode(protocol.permit(4, 17, "west", 5, 4))) == {
        "type": "permit",
        "seq": 4,
        "event": 17,
        "dir": "west",
        "from": 5,
        "to": 4,
    }


def test_mailbox_frame_matches_the_documented_example():
    frame = encode_frame("robot1", b"hi\0")
    assert frame.hex(" ") == "11 00 01 00 81 9e 07 72 6f 62 6f 74 31 00 03 00 68 69 00"
    assert decode_frame(frame) == ("robot1", b"hi\0")


def test_mailbox_text_round_trip_and_errors():
    msg = {"type": "done", "seq": 2, "cell": 6, "n": 9}
    payload = encode_text(msg)
    assert payload.endswith(b"\0") and b"\n" not in payload
    assert decode_text(payload) == msg
    with pytest.raises(ProtocolError):
        decode_text(b'{"type": "done"}')  # no NUL
    with pytest.raises(ProtocolError):
        decode_frame(encode_frame("robot1", b"x\0")[:-1])  # cut short
    bad = bytearray(encode_frame("robot1", b"x\0"))
    bad[5] = 0x9D  # not "write mailbox"
    with pytest.raises(ProtocolError):
        decode_frame(bytes(bad))


def test_frame_reader_cuts_frames_across_chunks_and_bounds_its_buffer():
    stream = encode_frame("robot2", encode_text({"type": "heartbeat", "n": 1})) + encode_frame(
        "robot2", encode_text({"type": "ack", "seq": 1, "n": 2})
    )
    reader = FrameReader()
    frames = []
    for i in range(0, len(stream), 5):
        frames += reader.feed(stream[i : i + 5])
    assert [decode_text(decode_frame(f)[1])["type"] for f in frames] == ["heartbeat", "ack"]
    assert not reader.buffer
    with pytest.raises(ProtocolError):
        reader.feed(b"\xff\xff" + b"\0" * 100)  # a 65535-byte frame is longer than any message
    assert len(reader.buffer) < MAX_FRAME


def test_rfcomm_needs_bluetooth():
    if bluetooth_available():
        pytest.skip("this Python has AF_BLUETOOTH; RFCOMM still needs a paired adapter to test")
    assert not hasattr(socket, "BTPROTO_RFCOMM") or not hasattr(socket, "AF_BLUETOOTH")
    with pytest.raises(OSError):
        rfcomm_listener("00:00:00:00:00:00")


def test_journal_chains_appends_and_survives_a_torn_last_line(tmp_path):
    path = tmp_path / "run.jsonl"
    j = Journal(path)
    j.append(Record.make("start", format=FORMAT, spec="x.des", spec_hash="0" * 64, robots=[1], settings={}))
    j.append(Record.make("permit", robot=1, seq=1, event=15, dir="south", **{"from": 0, "to": 7}))
    j.close()
    with open(path, "ab") as f:
        f.write(b'{"i": 3, "kind": "done", "rob')  # the crash came mid-write
    recs = read_journal(path)
    assert [(r.index, r.kind) for r in recs] == [(1, "start"), (2, "permit")]
    assert recs[1]["to"] == 7 and recs[1].durable
    j = Journal(path, fresh=False, after=recs[-1])
    j.append(Record.make("done", robot=1, seq=1, cell=7, event=15, count=1))
    j.close()
    recs = read_journal(path)
    assert [r.kind for r in recs] == ["start", "permit", "done"]
    assert path.read_bytes().endswith(b"\n")
    lines = path.read_bytes().split(b"\n")
    assert lines[1].startswith(b'{"i": 2, "kind": "permit", ') and b', "h": "' in lines[1]
    # The chain: each hash covers the previous hash and the line's own bytes.
    prev = ""
    for raw, rec in zip(lines, recs):
        body = raw[: raw.index(b', "h": ')] + b"}"
        assert rec.chain == chain_hash(prev, body)
        prev = rec.chain


def test_a_record_is_checked_against_its_kind():
    with pytest.raises(RecordError):
        Record.make("permit", robot=1, seq=1)  # fields missing
    with pytest.raises(RecordError):
        Record.make("done", robot="1", seq=1, cell=7, event=15, count=1)
    with pytest.raises(RecordError):
        Record.make("teleport", robot=1)


@pytest.mark.parametrize(
    "raw,reason",
    [
        (b"[" * 2000 + b"\n", "nested too deep"),
        (b'{"type": "fault", "seq": 1, "reason": ' + b"[" * 1500 + b"\n", "nested too deep"),
    ],
)
def test_deeply_nested_json_is_a_protocol_error(raw, reason):
    with pytest.raises(ProtocolError) as exc:
        decode_line(raw[:MAX_LINE])
    assert exc.value.reason == reason
    with pytest.raises(ProtocolError) as exc:
        decode_text(raw[:MAX_LINE].rstrip(b"\n") + b"\0")
    assert exc.value.reason == reason
