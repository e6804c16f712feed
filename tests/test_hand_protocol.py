"""The host codec against the shared vectors (the firmware checks the same file) and hypothesis."""
from __future__ import annotations

import json
import struct
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cvs_embedded.hand import protocol as P
from cvs_embedded.hand.errors import CrcError, FrameError, FrameTooLongError, HandProtocolError

VECTORS = json.loads((Path(__file__).parent / "data" / "hand_protocol_vectors.json").read_text())


def test_crc_is_ccitt_false_with_its_catalogue_check_value():
    assert VECTORS["crc"]["name"] == "CRC-16/CCITT-FALSE"
    assert P.crc16_ccitt_false(b"123456789") == 0x29B1 == VECTORS["crc"]["check"]
    for case in VECTORS["crc"]["cases"]:
        assert P.crc16_ccitt_false(case["data_ascii"].encode()) == case["crc"], case


def test_crc_is_incremental():
    assert P.crc16_ccitt_false(b"6789", P.crc16_ccitt_false(b"12345")) == 0x29B1


@pytest.mark.parametrize("case", VECTORS["cobs"], ids=lambda c: c["decoded"][:12] or "empty")
def test_cobs_vectors(case):
    dec, enc = bytes.fromhex(case["decoded"]), bytes.fromhex(case["encoded"])
    assert P.cobs_encode(dec) == enc
    assert P.cobs_decode(enc) == dec


@pytest.mark.parametrize("vec", VECTORS["valid_frames"], ids=lambda v: v["description"])
def test_valid_frames_encode_and_decode(vec):
    payload = bytes.fromhex(vec["payload"])
    wire = bytes.fromhex(vec["wire"])
    assert P.encode_frame(vec["seq"], vec["cmd"], payload) == wire
    assert wire.count(0) == 1 and wire[-1] == 0
    f = P.decode_frame(wire[:-1])
    assert (f.seq, f.cmd, f.payload) == (vec["seq"], vec["cmd"], payload)
    m = vec["meaning"]
    if "positions_pct" in m:
        assert list(P.unpack_six(payload[1:13])) == pytest.approx(m["positions_pct"])
        assert payload[0] == m["mask"]
    if "forces_pct" in m:
        forces = payload[13:25] if len(payload) == 25 else payload[1:13]
        assert list(P.unpack_six(forces)) == pytest.approx(m["forces_pct"])


@pytest.mark.parametrize("vec", VECTORS["invalid_frames"], ids=lambda v: v["description"])
def test_invalid_frames_are_classified(vec):
    events = list(P.FrameReader().feed(bytes.fromhex(vec["wire"])))
    assert len(events) == 1
    assert isinstance(events[0], FrameError)
    assert events[0].kind == vec["error"]
    if vec["error"] == "bad_crc":
        assert (events[0].seq, events[0].cmd) == (vec["seq"], vec["cmd"])


@pytest.mark.parametrize("vec", VECTORS["streams"], ids=lambda v: v["description"])
def test_streams_resynchronise(vec):
    events = list(P.FrameReader().feed(bytes.fromhex(vec["wire"])))
    kinds = ["frame" if isinstance(e, P.Frame) else e.kind for e in events]
    assert kinds == vec["events"]


@pytest.mark.parametrize("vec", VECTORS["exchanges"], ids=lambda v: v["description"])
def test_exchange_replies_decode_to_what_they_describe(vec):
    if not vec["reply"]:
        events = list(P.FrameReader().feed(bytes.fromhex(vec["request"])))
        assert all(isinstance(e, FrameError) and e.kind != "bad_crc" for e in events)
        return
    reply = P.decode_frame(bytes.fromhex(vec["reply"])[:-1])
    try:
        req = P.decode_frame(bytes.fromhex(vec["request"])[:-1])
        assert reply.seq == req.seq and reply.cmd == req.cmd | P.REPLY_BIT
    except CrcError as exc:
        assert reply.cmd == P.NAK and reply.seq == exc.seq and reply.payload == bytes([P.Status.BAD_CRC, exc.cmd])
    except FrameError:
        assert reply.status in (P.Status.BAD_VERSION, P.Status.BAD_LENGTH)


def test_the_reader_delivers_frames_split_at_any_byte():
    wire = b"".join(bytes.fromhex(v["wire"]) for v in VECTORS["valid_frames"])
    for step in (1, 2, 3, 7, 64):
        r = P.FrameReader()
        got = []
        for i in range(0, len(wire), step):
            got += list(r.feed(wire[i:i + step]))
        assert [(f.seq, f.cmd) for f in got] == [(v["seq"], v["cmd"]) for v in VECTORS["valid_frames"]]
        assert r.pending == 0


def test_encoder_rejects_bad_arguments_with_clear_messages():
    with pytest.raises(ValueError, match="at most 64"):
        P.encode_frame(0, 1, bytes(65))
    with pytest.raises(ValueError, match="seq must be an integer"):
        P.encode_frame(256, 1)
    with pytest.raises(ValueError, match=r"positions\[2\] \(middle\) = 100.5 is out of range"):
        P.pack_targets([0, 0, 100.5, 0, 0, 0])
    with pytest.raises(ValueError, match="needs 6 values"):
        P.pack_targets([0, 0, 0])
    with pytest.raises(ValueError, match="out of range"):
        P.pack_targets([float("nan")] * 6)
    with pytest.raises(TypeError, match="must be a number"):
        P.pack_targets(["10"] * 6)
    with pytest.raises(ValueError, match="mask"):
        P.pack_targets([0] * 6, mask=0)
    with pytest.raises(ValueError, match="watchdog"):
        P.pack_watchdog(5, 20)
    with pytest.raises(ValueError, match="stream rate"):
        P.pack_stream(500)


def test_reply_payload_parsers_reject_wrong_sizes():
    with pytest.raises(HandProtocolError, match="expected 27"):
        P.HandStatus.unpack(bytes(26))
    with pytest.raises(HandProtocolError, match="expected 12"):
        P.unpack_six(bytes(11))
    st = P.HandStatus.unpack(bytes([1, 0x03]) + bytes([3] * 6) + bytes([0x3F, 0, 0]) +
                             struct.pack("<IHHHHHH", 1234, 300, 5, 6, 7, 8, 2000))
    assert st.fault == P.Fault.WATCHDOG and st.fault_latched and st.modes == (P.Mode.SAFE,) * 6
    assert (st.uptime_ms, st.watchdog_ms, st.applied, st.safe_force_pct) == (1234, 300, 5, 20.0)


# --------------------------------------------------------------------------------------------
# hypothesis
# --------------------------------------------------------------------------------------------
@given(st.binary(max_size=400))
@settings(max_examples=400, deadline=None)
def test_decode_of_arbitrary_bytes_raises_only_frame_errors(data):
    chunk = data.replace(b"\x00", b"")
    try:
        f = P.decode_frame(chunk)
    except FrameError:
        return
    assert f.version == P.PROTOCOL_VERSION and len(f.payload) <= P.MAX_PAYLOAD


@given(st.lists(st.binary(max_size=120), max_size=30))
@settings(max_examples=300, deadline=None)
def test_reader_on_arbitrary_streams_is_bounded_and_total(chunks):
    r = P.FrameReader()
    delimiters = events = 0
    for c in chunks:
        delimiters += c.count(0)
        for ev in r.feed(c):
            assert isinstance(ev, (P.Frame, FrameError))
            events += 1
        assert len(r._buf) <= P.MAX_ENCODED
    assert events <= delimiters  # at most one event per delimiter (empty frames give none)


@given(st.integers(0, 255), st.integers(0, 255), st.binary(max_size=P.MAX_PAYLOAD))
def test_encode_decode_round_trip(seq, cmd, payload):
    wire = P.encode_frame(seq, cmd, payload)
    assert 0 not in wire[:-1]
    assert len(wire) <= P.MAX_ENCODED + 1
    f = P.decode_frame(wire[:-1])
    assert (f.seq, f.cmd, f.payload) == (seq, cmd, payload)


@given(st.binary(max_size=600))
def test_cobs_round_trip(data):
    enc = P.cobs_encode(data)
    assert 0 not in enc
    assert len(enc) <= len(data) + len(data) // 254 + 1
    assert P.cobs_decode(enc) == data


@given(st.integers(0, 255), st.integers(0, 255), st.binary(max_size=P.MAX_PAYLOAD), st.data())
def test_any_single_bit_error_in_a_frame_body_is_detected(seq, cmd, payload, data):
    body = bytearray(P.encode_body(seq, cmd, payload))
    bit = data.draw(st.integers(0, len(body) * 8 - 1))
    body[bit // 8] ^= 1 << (bit % 8)
    with pytest.raises(FrameError):
        P.decode_frame(P.cobs_encode(bytes(body)))


@given(st.binary(min_size=P.MAX_ENCODED + 1, max_size=3000))
def test_oversized_frames_are_reported_not_buffered(data):
    data = data.replace(b"\x00", b"\x01")
    r = P.FrameReader()
    assert list(r.feed(data)) == []
    assert len(r._buf) <= P.MAX_ENCODED
    (ev,) = list(r.feed(b"\x00"))
    assert isinstance(ev, FrameTooLongError)
