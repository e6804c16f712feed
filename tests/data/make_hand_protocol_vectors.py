"""Regenerate hand_protocol_vectors.json (the shared test vectors of the hand protocol).

    PYTHONPATH=python python3 tests/data/make_hand_protocol_vectors.py

The firmware (C++, firmware_sim/tests/test_vectors.cpp) and the host (Python,
tests/test_hand_protocol.py) both check against the file; the CRC catalogue values and the
published COBS examples anchor it independently of either codec.
"""
from __future__ import annotations

import json
import struct
from pathlib import Path

from cvs_embedded.hand import protocol as p


def hexs(b: bytes) -> str:
    return b.hex()


def frame(desc, seq, cmd, payload=b"", meaning=None):
    return {"description": desc, "seq": seq, "cmd": int(cmd), "payload": hexs(payload),
            "wire": hexs(p.encode_frame(seq, int(cmd), payload)), "meaning": meaning or {}}


def main() -> None:
    crc = [
        {"data_ascii": "123456789", "crc": 0x29B1, "note": "CRC-16/CCITT-FALSE catalogue check value"},
        {"data_ascii": "", "crc": 0xFFFF, "note": "init value, no data"},
        {"data_ascii": "A", "crc": 0xB915},
        {"data_ascii": "The quick brown fox jumps over the lazy dog", "crc": 0x8FDD},
    ]
    for c in crc:
        assert p.crc16_ccitt_false(c["data_ascii"].encode()) == c["crc"], c
    # The examples of the COBS article on Wikipedia (after Cheshire & Baker 1999).
    r = bytes(range(1, 255)).hex()          # 01..FE
    cobs_cases = [
        ("", "01"),
        ("00", "0101"),
        ("0000", "010101"),
        ("001100", "01021101"),
        ("11220033", "0311220233"),
        ("11223344", "0511223344"),
        ("11000000", "0211010101"),
        (r, "ff" + r),
        ("00" + r, "01ff" + r),
        (bytes(range(1, 256)).hex(), "ff" + r + "02ff"),
        (bytes(range(2, 256)).hex() + "00", "ff" + bytes(range(2, 256)).hex() + "0101"),
        (bytes(range(3, 256)).hex() + "0001", "fe" + bytes(range(3, 256)).hex() + "0201"),
    ]
    cobs = []
    for dec, enc in cobs_cases:
        got = p.cobs_encode(bytes.fromhex(dec)).hex()
        assert got == enc, (dec, got, enc)
        assert p.cobs_decode(bytes.fromhex(enc)).hex() == dec
        cobs.append({"decoded": dec, "encoded": enc})

    pos = struct.pack("<6H", 1500, 1000, 1000, 1000, 1000, 8500)
    frc = struct.pack("<6H", 3000, 3000, 3000, 3000, 3000, 4000)
    valid = [
        frame("ping, no payload", 0x00, p.Command.PING),
        frame("ping with echo data", 0x2A, p.Command.PING, b"\x00\x01\x02\x00"),
        frame("get version", 0x01, p.Command.GET_VERSION),
        frame("set positions: all motors, preshape PL", 0x07, p.Command.SET_POSITIONS, b"\x3f" + pos,
              {"mask": 0x3F, "positions_pct": [15, 10, 10, 10, 10, 85]}),
        frame("set forces: index and thumb 20 %", 0x08, p.Command.SET_FORCES,
              b"\x03" + struct.pack("<6H", 2000, 2000, 0, 0, 0, 0),
              {"mask": 0x03, "forces_pct": [20, 20, 0, 0, 0, 0]}),
        frame("set both: neutral 60 % with 30 % force caps", 0xFE, p.Command.SET_BOTH,
              b"\x3f" + struct.pack("<6H", *[6000] * 6) + struct.pack("<6H", *[3000] * 6),
              {"mask": 0x3F, "positions_pct": [60] * 6, "forces_pct": [30] * 6}),
        frame("set both: PL", 0xFF, p.Command.SET_BOTH, b"\x3f" + pos + frc),
        frame("read positions", 0x10, p.Command.READ_POSITIONS),
        frame("read forces", 0x11, p.Command.READ_FORCES),
        frame("read status", 0x12, p.Command.READ_STATUS),
        frame("read all", 0x13, p.Command.READ_ALL),
        frame("stop", 0x14, p.Command.STOP),
        frame("clear fault", 0x15, p.Command.CLEAR_FAULT),
        frame("set watchdog 300 ms, safe force 20 %", 0x16, p.Command.SET_WATCHDOG, struct.pack("<HH", 300, 2000),
              {"timeout_ms": 300, "safe_force_pct": 20}),
        frame("stream at 50 Hz", 0x17, p.Command.SET_STREAM, struct.pack("<H", 50), {"rate_hz": 50}),
        frame("reply OK to ping seq 0", 0x00, 0x81, b"\x00"),
        frame("reply OUT_OF_RANGE to set positions", 0x07, 0x90, b"\x05"),
        frame("NAK (bad CRC) for seq 3, cmd 0x22", 0x03, p.NAK, b"\x01\x22"),
        frame("telemetry", 0x09, p.TELEMETRY, struct.pack("<IBB", 1234, 0x10, 0) + pos + frc),
        frame("maximum payload (64 bytes, all zero)", 0x40, p.Command.PING, bytes(64)),
        frame("maximum payload (64 bytes, no zero)", 0x41, p.Command.PING, bytes(range(1, 65))),
    ]
    # Invalid frames: wire bytes including the final delimiter, and what the parser must say.
    good = bytes.fromhex(valid[3]["wire"])[:-1]
    body = p.cobs_decode(good)
    bad_crc = bytearray(body)
    bad_crc[-1] ^= 0x01
    flipped_payload = bytearray(body)
    flipped_payload[6] ^= 0x40
    v2 = bytes((2,)) + body[1:-2]
    v2 = v2 + struct.pack(">H", p.crc16_ccitt_false(v2))
    badlen = bytes((1, 5, 0x22, 3))
    badlen = badlen + struct.pack(">H", p.crc16_ccitt_false(badlen))
    short = bytes((1, 2, 0x22))
    invalid = [
        {"description": "CRC low bit flipped", "wire": hexs(p.cobs_encode(bytes(bad_crc)) + b"\x00"),
         "error": "bad_crc", "seq": 7, "cmd": 0x10},
        {"description": "payload bit flipped", "wire": hexs(p.cobs_encode(bytes(flipped_payload)) + b"\x00"),
         "error": "bad_crc", "seq": 7, "cmd": 0x10},
        {"description": "protocol version 2", "wire": hexs(p.cobs_encode(v2) + b"\x00"), "error": "bad_version",
         "seq": 7, "cmd": 0x10},
        {"description": "length field 3 but no payload", "wire": hexs(p.cobs_encode(badlen) + b"\x00"),
         "error": "bad_length", "seq": 5, "cmd": 0x22},
        {"description": "body of 3 bytes", "wire": hexs(p.cobs_encode(short) + b"\x00"), "error": "too_short"},
        {"description": "single code byte 0x01 (empty body)", "wire": "0100", "error": "too_short"},
        {"description": "COBS code points past the end", "wire": "0501020300", "error": "cobs_error"},
        {"description": "80 non-zero bytes without a delimiter", "wire": "07" * 80 + "00", "error": "oversized"},
        {"description": "truncated frame (last 3 bytes lost)", "wire": hexs(good[:-3] + b"\x00"),
         "error": "cobs_error"},
    ]
    for inv in invalid:
        w = bytes.fromhex(inv["wire"])
        got = list(p.FrameReader().feed(w))
        assert len(got) == 1 and isinstance(got[0], p.FrameError), (inv, got)
    # Streams: a sequence of bytes and the frames/errors it must yield, in order.
    streams = [
        {"description": "noise, then a valid frame: resynchronises on the delimiter",
         "wire": "ff13370a" + "00" + valid[0]["wire"], "events": ["cobs_error", "frame"]},
        {"description": "idle delimiters between frames are ignored",
         "wire": "0000" + valid[2]["wire"] + "00" + valid[0]["wire"], "events": ["frame", "frame"]},
        {"description": "oversized garbage then a valid frame",
         "wire": "55" * 200 + "00" + valid[9]["wire"], "events": ["oversized", "frame"]},
    ]
    # Exchanges the firmware must answer byte for byte (deterministic replies).
    ex = []

    def exchange(desc, req, rep_cmd, rep_payload):
        ex.append({"description": desc, "request": hexs(req),
                   "reply": hexs(p.encode_frame(p.decode_frame(req[:-1]).seq if req[-1:] == b"\x00" and
                                                _ok(req) else rep_cmd[1], rep_cmd[0], rep_payload))})

    def _ok(req):
        try:
            p.decode_frame(req[:-1])
            return True
        except p.FrameError:
            return False

    ver = bytes([0x00, 1, 0, 1, 0, 6]) + struct.pack("<H", 1000) + bytes([64]) + b"CVS-SIM\x00"
    exchange("ping echoes its data", p.encode_frame(0x2A, p.Command.PING, b"\x00\x01\x02\x00"),
             (0x81, 0x2A), b"\x00\x00\x01\x02\x00")
    exchange("get version", p.encode_frame(0x01, p.Command.GET_VERSION), (0x82, 0x01), ver)
    exchange("position above 100 % is OUT_OF_RANGE", p.encode_frame(
        0x33, p.Command.SET_POSITIONS, b"\x01" + struct.pack("<6H", 10001, 0, 0, 0, 0, 0)), (0x90, 0x33), b"\x05")
    exchange("mask 0 is OUT_OF_RANGE", p.encode_frame(
        0x34, p.Command.SET_POSITIONS, b"\x00" + struct.pack("<6H", 0, 0, 0, 0, 0, 0)), (0x90, 0x34), b"\x05")
    exchange("SET_POSITIONS with 5 motors is BAD_LENGTH", p.encode_frame(
        0x35, p.Command.SET_POSITIONS, b"\x1f" + struct.pack("<5H", 0, 0, 0, 0, 0)), (0x90, 0x35), b"\x04")
    exchange("unknown command 0x55", p.encode_frame(0x36, 0x55), (0xD5, 0x36), b"\x03")
    exchange("stream at 500 Hz is OUT_OF_RANGE", p.encode_frame(0x37, p.Command.SET_STREAM, struct.pack("<H", 500)),
             (0xC1, 0x37), b"\x05")
    exchange("watchdog of 5 ms is OUT_OF_RANGE", p.encode_frame(0x38, p.Command.SET_WATCHDOG,
                                                                struct.pack("<HH", 5, 2000)), (0xC0, 0x38), b"\x05")
    ex.append({"description": "bad CRC is answered with a NAK echoing seq and cmd",
               "request": invalid[0]["wire"], "reply": hexs(p.encode_frame(7, p.NAK, b"\x01\x10"))})
    ex.append({"description": "wrong version is answered with BAD_VERSION and our version",
               "request": invalid[2]["wire"], "reply": hexs(p.encode_frame(7, 0x90, b"\x02\x01"))})
    ex.append({"description": "a length mismatch is answered with BAD_LENGTH",
               "request": invalid[3]["wire"], "reply": hexs(p.encode_frame(5, 0xA2, b"\x04"))})
    for inv in (invalid[4], invalid[5], invalid[6], invalid[7], invalid[8]):
        ex.append({"description": f"no reply: {inv['description']}", "request": inv["wire"], "reply": ""})

    out = {
        "protocol_version": p.PROTOCOL_VERSION,
        "crc": {"name": "CRC-16/CCITT-FALSE", "poly": 0x1021, "init": 0xFFFF, "refin": False, "refout": False,
                "xorout": 0, "check": 0x29B1, "cases": crc},
        "cobs": cobs,
        "valid_frames": valid,
        "invalid_frames": invalid,
        "streams": streams,
        "exchanges": ex,
    }
    path = Path(__file__).with_name("hand_protocol_vectors.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path.name}: {len(valid)} valid, {len(invalid)} invalid frames, {len(ex)} exchanges")


if __name__ == "__main__":
    main()
