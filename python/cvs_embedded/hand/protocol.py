"""Codec of the hand link protocol (``docs/protocol.md``), version 1.

A frame on the wire is ``COBS(body) + b"\\x00"`` with::

    body = version u8 | seq u8 | cmd u8 | len u8 | payload[len] | crc16 (big-endian)

where the CRC is CRC-16/CCITT-FALSE over ``version .. payload``. Payload integers are
little-endian. Replies carry ``cmd | 0x80`` and the request's ``seq``; their payload starts with
a :class:`Status` byte. The firmware end is ``firmware_sim/src/protocol.cpp``; both are checked
against ``tests/data/hand_protocol_vectors.json``.
"""
from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import Iterator, Sequence

from .errors import (
    CobsError,
    CrcError,
    FrameError,
    FrameTooLongError,
    FrameTooShortError,
    HandProtocolError,
    LengthError,
    VersionError,
)

PROTOCOL_VERSION = 1
MAX_PAYLOAD = 64
HEADER_SIZE = 4
CRC_SIZE = 2
MIN_BODY = HEADER_SIZE + CRC_SIZE
MAX_BODY = HEADER_SIZE + MAX_PAYLOAD + CRC_SIZE
MAX_ENCODED = MAX_BODY + (MAX_BODY + 253) // 254
DELIMITER = 0x00
N_MOTORS = 6
FULL_SCALE = 10000  # 100.00 % in units of 0.01 %
MOTOR_NAMES = ("thumb_flexion", "index", "middle", "ring", "little", "thumb_rotation")
REPLY_BIT = 0x80
TELEMETRY = 0xE0
NAK = 0xFF
MISSING_CONTACT = 0xFFFF


class Command(enum.IntEnum):
    PING = 0x01
    GET_VERSION = 0x02
    SET_POSITIONS = 0x10
    SET_FORCES = 0x11
    SET_BOTH = 0x12
    READ_POSITIONS = 0x20
    READ_FORCES = 0x21
    READ_STATUS = 0x22
    READ_ALL = 0x23
    STOP = 0x30
    CLEAR_FAULT = 0x31
    SET_WATCHDOG = 0x40
    SET_STREAM = 0x41
    SIM_SET_OBJECT = 0x70


# Commands a host may re-send when a reply is lost: the same frame (same seq) is answered from
# the hand's reply cache, and re-applying the same absolute value changes nothing anyway.
# CLEAR_FAULT is excluded: a retry could acknowledge a fault that latched after the first try.
IDEMPOTENT = frozenset({
    Command.PING, Command.GET_VERSION, Command.READ_POSITIONS, Command.READ_FORCES,
    Command.READ_STATUS, Command.READ_ALL, Command.STOP, Command.SET_POSITIONS, Command.SET_FORCES,
    Command.SET_BOTH, Command.SET_WATCHDOG, Command.SET_STREAM,
})


class Status(enum.IntEnum):
    OK = 0x00
    BAD_CRC = 0x01
    BAD_VERSION = 0x02
    UNKNOWN_COMMAND = 0x03
    BAD_LENGTH = 0x04
    OUT_OF_RANGE = 0x05
    FAULT_LATCHED = 0x06


class Fault(enum.IntEnum):
    NONE = 0
    WATCHDOG = 1
    OVER_FORCE = 2


class Mode(enum.IntEnum):
    HOLD = 0
    POSITION = 1
    FORCE = 2
    SAFE = 3


class StatusFlag(enum.IntFlag):
    FAULT = 1 << 0
    WATCHDOG = 1 << 1
    STREAMING = 1 << 2
    MOVING = 1 << 3
    AT_TARGET = 1 << 4


class ObjectFlag(enum.IntFlag):
    PRESENT = 1 << 0
    CONTACT = 1 << 1
    LIFTED = 1 << 2
    SLIPPING = 1 << 3
    DROPPED = 1 << 4


# --------------------------------------------------------------------------------------------
# CRC and COBS
# --------------------------------------------------------------------------------------------
def _crc_table() -> list[int]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return table


_CRC_TABLE = _crc_table()


def crc16_ccitt_false(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection); ``b"123456789"`` -> 0x29B1."""
    for b in data:
        crc = ((crc << 8) & 0xFFFF) ^ _CRC_TABLE[((crc >> 8) ^ b) & 0xFF]
    return crc


def cobs_encode(data: bytes) -> bytes:
    """Consistent Overhead Byte Stuffing: the result contains no 0x00 byte."""
    out = bytearray([0])
    code_at = 0
    code = 1
    n = len(data)
    for i, b in enumerate(data):
        if b:
            out.append(b)
            code += 1
        if b == 0 or code == 0xFF:
            out[code_at] = code
            code = 1
            if b == 0 or i + 1 < n:
                code_at = len(out)
                out.append(0)
            else:
                return bytes(out)
    out[code_at] = code
    return bytes(out)


def cobs_decode(data: bytes) -> bytes:
    """Inverse of :func:`cobs_encode`; raises :class:`CobsError` on invalid input."""
    out = bytearray()
    i, n = 0, len(data)
    while i < n:
        code = data[i]
        i += 1
        if code == 0:
            raise CobsError(f"COBS: zero byte at offset {i - 1} inside a frame")
        run = code - 1
        if run > n - i:
            raise CobsError(f"COBS: code byte {code} at offset {i - 1} points past the end of the {n}-byte frame")
        chunk = data[i:i + run]
        if 0 in chunk:
            raise CobsError(f"COBS: zero byte at offset {i + chunk.index(0)} inside a frame")
        out += chunk
        i += run
        if code != 0xFF and i < n:
            out.append(0)
    return bytes(out)


# --------------------------------------------------------------------------------------------
# Frames
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Frame:
    seq: int
    cmd: int
    payload: bytes = b""
    version: int = PROTOCOL_VERSION

    @property
    def is_reply(self) -> bool:
        return self.cmd != TELEMETRY and bool(self.cmd & REPLY_BIT)

    @property
    def status(self) -> Status | int | None:
        """The status byte of a reply (None for requests, telemetry or an empty payload)."""
        if not self.is_reply or not self.payload:
            return None
        try:
            return Status(self.payload[0])
        except ValueError:
            return self.payload[0]


def encode_body(seq: int, cmd: int, payload: bytes = b"", version: int = PROTOCOL_VERSION) -> bytes:
    for name, v in (("seq", seq), ("cmd", cmd), ("version", version)):
        if not isinstance(v, int) or not 0 <= v <= 0xFF:
            raise ValueError(f"{name} must be an integer in [0, 255], got {v!r}")
    payload = bytes(payload)
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload is {len(payload)} bytes; at most {MAX_PAYLOAD} fit in a frame")
    head = bytes((version, seq, cmd, len(payload))) + payload
    return head + struct.pack(">H", crc16_ccitt_false(head))


def encode_frame(seq: int, cmd: int, payload: bytes = b"", version: int = PROTOCOL_VERSION) -> bytes:
    """Encode one frame including its trailing 0x00 delimiter."""
    return cobs_encode(encode_body(seq, cmd, payload, version)) + b"\x00"


def decode_frame(encoded: bytes) -> Frame:
    """Decode the bytes between two delimiters (without the delimiter).

    Raises a :class:`FrameError` subclass saying what is wrong; never anything else.
    """
    encoded = bytes(encoded)
    if len(encoded) > MAX_ENCODED:
        raise FrameTooLongError(f"frame of {len(encoded)} bytes exceeds the maximum of {MAX_ENCODED}")
    if not encoded:
        raise FrameTooShortError("empty frame")
    body = cobs_decode(encoded)
    if len(body) < MIN_BODY:
        raise FrameTooShortError(f"frame body is {len(body)} bytes; header and CRC need {MIN_BODY}")
    version, seq, cmd, length = body[0], body[1], body[2], body[3]
    got = int.from_bytes(body[-2:], "big")
    want = crc16_ccitt_false(body[:-2])
    if got != want:
        raise CrcError(f"CRC mismatch: frame says 0x{got:04X}, content gives 0x{want:04X}", seq=seq, cmd=cmd)
    if version != PROTOCOL_VERSION:
        raise VersionError(f"protocol version {version}; this host speaks version {PROTOCOL_VERSION}")
    if length + MIN_BODY != len(body):
        raise LengthError(f"length field says {length} payload bytes, frame carries {len(body) - MIN_BODY}")
    return Frame(seq=seq, cmd=cmd, payload=body[HEADER_SIZE:-2], version=version)


class FrameReader:
    """Incremental framing of a byte stream on the 0x00 delimiter.

    ``feed(data)`` yields a :class:`Frame` or a :class:`FrameError` for every delimiter seen,
    in order. Bytes beyond :data:`MAX_ENCODED` before a delimiter are dropped (the frame is
    reported as too long when its delimiter arrives), so memory stays bounded whatever arrives.
    """

    def __init__(self) -> None:
        self._buf = bytearray()
        self._overflow = 0

    def feed(self, data: bytes) -> Iterator[Frame | FrameError]:
        start = 0
        data = bytes(data)
        while True:
            end = data.find(b"\x00", start)
            if end < 0:
                self._append(data[start:])
                return
            self._append(data[start:end])
            start = end + 1
            buf, overflow = bytes(self._buf), self._overflow
            self._buf.clear()
            self._overflow = 0
            if overflow:
                yield FrameTooLongError(
                    f"frame of {len(buf) + overflow} bytes exceeds the maximum of {MAX_ENCODED}; discarded")
            elif buf:
                try:
                    yield decode_frame(buf)
                except FrameError as exc:
                    yield exc

    def _append(self, chunk: bytes) -> None:
        room = MAX_ENCODED - len(self._buf)
        if len(chunk) <= room and not self._overflow:
            self._buf += chunk
        else:
            self._buf += chunk[:max(room, 0)]
            self._overflow += len(chunk) - max(room, 0)

    @property
    def pending(self) -> int:
        """Bytes held since the last delimiter."""
        return len(self._buf) + self._overflow


# --------------------------------------------------------------------------------------------
# Payloads
# --------------------------------------------------------------------------------------------
def pct_to_u16(value: float, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"{name} must be a number in [0, 100] %, got {value!r}")
    if not 0.0 <= value <= 100.0:  # also rejects NaN
        raise ValueError(f"{name} = {value!r} is out of range [0, 100] %")
    return int(round(value * 100.0))


def _six(values: Sequence[float], what: str) -> list[int]:
    vals = list(values)
    if len(vals) != N_MOTORS:
        raise ValueError(f"{what} needs {N_MOTORS} values ({', '.join(MOTOR_NAMES)}), got {len(vals)}")
    return [pct_to_u16(v, f"{what}[{i}] ({MOTOR_NAMES[i]})") for i, v in enumerate(vals)]


def _mask(mask: int) -> int:
    if isinstance(mask, bool) or not isinstance(mask, int) or not 1 <= mask <= 0x3F:
        raise ValueError(f"motor mask must be an integer in [1, 0x3F] selecting motors 0-5, got {mask!r}")
    return mask


def pack_targets(values: Sequence[float], mask: int = 0x3F, what: str = "positions") -> bytes:
    """Payload of SET_POSITIONS / SET_FORCES: mask u8 + six u16 in 0.01 %."""
    return bytes([_mask(mask)]) + struct.pack("<6H", *_six(values, what))


def pack_both(positions: Sequence[float], forces: Sequence[float], mask: int = 0x3F) -> bytes:
    """Payload of SET_BOTH: mask u8 + six positions + six force caps (u16, 0.01 %)."""
    return bytes([_mask(mask)]) + struct.pack("<12H", *_six(positions, "positions"), *_six(forces, "forces"))


def pack_watchdog(timeout_ms: int, safe_force_pct: float) -> bytes:
    if isinstance(timeout_ms, bool) or not isinstance(timeout_ms, int) or not (
            timeout_ms == 0 or 10 <= timeout_ms <= 60000):
        raise ValueError(f"watchdog timeout must be 0 (off) or 10..60000 ms, got {timeout_ms!r}")
    return struct.pack("<HH", timeout_ms, pct_to_u16(safe_force_pct, "safe_force_pct"))


def pack_stream(rate_hz: int) -> bytes:
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, int) or not 0 <= rate_hz <= 200:
        raise ValueError(f"stream rate must be an integer 0 (off) .. 200 Hz, got {rate_hz!r}")
    return struct.pack("<H", rate_hz)


def pack_object(contact_pct: Sequence[float | None], *, stiffness_n_per_pct: float = 2.0, mass_g: int = 100,
                friction: float = 0.8, lift_delay_ms: int = 500) -> bytes:
    """Payload of SIM_SET_OBJECT (simulator only). ``None`` in ``contact_pct``: that finger misses."""
    cs = list(contact_pct)
    if len(cs) != N_MOTORS:
        raise ValueError(f"contact_pct needs {N_MOTORS} values, got {len(cs)}")
    raw = [MISSING_CONTACT if c is None else pct_to_u16(c, f"contact_pct[{i}]") for i, c in enumerate(cs)]
    if not 0.01 <= stiffness_n_per_pct <= 655.35:
        raise ValueError(f"stiffness_n_per_pct must be in [0.01, 655.35], got {stiffness_n_per_pct!r}")
    if not 0.01 <= friction <= 2.55:
        raise ValueError(f"friction must be in [0.01, 2.55], got {friction!r}")
    if not 0 <= mass_g <= 65535 or not 0 <= lift_delay_ms <= 65535:
        raise ValueError("mass_g and lift_delay_ms must be in [0, 65535]")
    return struct.pack("<6HHHBH", *raw, int(round(stiffness_n_per_pct * 100)), int(mass_g),
                       int(round(friction * 100)), int(lift_delay_ms))


def _need(data: bytes, n: int, what: str) -> None:
    if len(data) != n:
        raise HandProtocolError(f"{what} reply carries {len(data)} data bytes, expected {n}")


def unpack_six(data: bytes, what: str = "positions") -> tuple[float, ...]:
    _need(data, 2 * N_MOTORS, what)
    return tuple(v / 100.0 for v in struct.unpack("<6H", data))


@dataclass(frozen=True)
class VersionInfo:
    protocol: int
    firmware: tuple[int, int, int]
    n_motors: int
    control_hz: int
    max_payload: int
    model: str

    @classmethod
    def unpack(cls, data: bytes) -> "VersionInfo":
        _need(data, 16, "GET_VERSION")
        proto, ma, mi, pa, n, hz, mp = struct.unpack("<BBBBBHB", data[:8])
        return cls(proto, (ma, mi, pa), n, hz, mp, data[8:].split(b"\x00", 1)[0].decode("ascii", "replace"))


@dataclass(frozen=True)
class HandStatus:
    fault: Fault | int
    flags: StatusFlag
    modes: tuple[Mode | int, ...]
    at_target: int            # bit i: motor i at its target (position) or force
    contact: int              # bit i: motor i's finger touches the object
    object_flags: ObjectFlag
    uptime_ms: int
    watchdog_ms: int
    applied: int              # state-changing commands executed since power-up (mod 2^16)
    rx_ok: int
    rx_errors: int
    duplicates: int           # retried frames answered from the reply cache
    safe_force_pct: float

    @property
    def fault_latched(self) -> bool:
        return bool(self.flags & StatusFlag.FAULT)

    @classmethod
    def unpack(cls, data: bytes) -> "HandStatus":
        _need(data, 27, "READ_STATUS")
        fault, flags = data[0], data[1]
        modes = tuple(_enum(Mode, m) for m in data[2:8])
        at, contact, obj = data[8], data[9], data[10]
        uptime, wd, applied, ok, err, dup, sf = struct.unpack("<IHHHHHH", data[11:27])
        return cls(_enum(Fault, fault), StatusFlag(flags), modes, at, contact, ObjectFlag(obj), uptime, wd,
                   applied, ok, err, dup, sf / 100.0)


@dataclass(frozen=True)
class Telemetry:
    seq: int
    uptime_ms: int
    flags: StatusFlag
    fault: Fault | int
    positions: tuple[float, ...]
    forces: tuple[float, ...]

    @classmethod
    def unpack(cls, seq: int, data: bytes) -> "Telemetry":
        _need(data, 6 + 4 * N_MOTORS, "telemetry")
        uptime, flags, fault = struct.unpack("<IBB", data[:6])
        return cls(seq, uptime, StatusFlag(flags), _enum(Fault, fault), unpack_six(data[6:18]),
                   unpack_six(data[18:30], "forces"))


def _enum(cls, v: int):
    try:
        return cls(v)
    except ValueError:
        return v
