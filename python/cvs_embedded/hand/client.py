"""The host end of the hand link: :class:`Hand`, a pyserial client of the hand protocol.

::

    from cvs_embedded.hand import Hand
    with Hand("/dev/ttyUSB0") as hand:          # or a pty path, or "socket://127.0.0.1:5555"
        hand.neutral()
        hand.preshape("PM")
        hand.wait_settled()
        hand.close("PM")
        print(hand.status())
    # on exit (or hand.disconnect()): streaming off, motion stopped (fingers hold), watchdog off

Every command gets a reply echoing its sequence number. A lost reply is retried (the same
frame, same seq, which the hand answers from its reply cache without applying it again) only
for idempotent commands; a NAK (the hand saw a bad CRC, so it did not execute) is always
re-sent. pyserial returns short reads on timeout without raising, so the reader frames on the
0x00 delimiter and never trusts a partial read.
"""
from __future__ import annotations

import collections
import random
import threading
import time
from dataclasses import dataclass
from typing import Any, Deque, Sequence

import serial

from . import protocol as P
from .config import GraspEntry, GraspTable, HandLink
from .errors import (
    FrameError,
    HandCommandError,
    HandFaultError,
    HandLinkError,
    HandProtocolError,
    HandRangeError,
    HandTimeoutError,
)

_READ_SLICE_S = 0.02  # pyserial read timeout per call; the transaction deadline is separate


@dataclass
class LinkStats:
    sent: int = 0             # frames written (including retries)
    retries: int = 0          # re-sends after a timeout
    naks: int = 0             # re-sends after the hand reported a bad CRC
    timeouts: int = 0
    stale: int = 0            # replies to an earlier seq, discarded
    bad_frames: int = 0       # received frames that failed to decode
    telemetry: int = 0


class Hand:
    """Client of a hand (or of ``cvs-firmware-sim``) on any pyserial URL.

    ``port``, ``baudrate``, ``timeout_s``, ``retries``, ``watchdog_ms``, ``keepalive`` default to
    the ``[hand_link]`` section of ``config``; the grasp table is ``[grasps]``.
    """

    def __init__(self, port: str | None = None, *, config: Any = None, baudrate: int | None = None,
                 timeout_s: float | None = None, retries: int | None = None, watchdog_ms: int | None = None,
                 keepalive: bool | None = None, configure: bool = True):
        from ..config import load_config

        cfg = load_config(config)
        link: HandLink = cfg.section("hand_link")
        self.grasps: GraspTable = cfg.section("grasps")
        self.link = link
        self.port = port if port is not None else link.port
        self.timeout_s = float(link.timeout_s if timeout_s is None else timeout_s)
        self.retries = int(link.retries if retries is None else retries)
        self.watchdog_ms = int(link.watchdog_ms if watchdog_ms is None else watchdog_ms)
        self._keepalive_on = link.keepalive if keepalive is None else bool(keepalive)
        if not self.timeout_s > 0:
            raise ValueError(f"timeout_s must be > 0, got {self.timeout_s!r}")
        if self.retries < 0:
            raise ValueError(f"retries must be >= 0, got {self.retries!r}")
        baud = int(link.baudrate if baudrate is None else baudrate)
        self.stats = LinkStats()
        self._lock = threading.RLock()
        self._reader = P.FrameReader()
        self._telemetry: Deque[P.Telemetry] = collections.deque(maxlen=4096)
        self._seq = random.randrange(256)  # a fresh session rarely reuses the hand's cached seq
        self._resync = True                # send a delimiter first: flush any partial frame
        self._last_io = time.monotonic()   # last write: only host -> hand traffic feeds the watchdog
        self._closed = False
        self._stop_keepalive = threading.Event()
        self._keepalive_thread: threading.Thread | None = None
        #: perf_counter() right after the last byte of the last command was handed to the port
        self.last_sent_at: float | None = None
        #: size in bytes of the last command frame on the wire
        self.last_frame_bytes = 0
        try:
            self._ser = serial.serial_for_url(self.port, baudrate=baud, timeout=_READ_SLICE_S, write_timeout=1.0)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise HandLinkError(f"cannot open hand port {self.port!r}: {exc}") from exc
        try:
            self._ser.reset_input_buffer()
            if configure:
                self.version_info = self.version()
                if self.version_info.protocol != P.PROTOCOL_VERSION or self.version_info.n_motors != P.N_MOTORS:
                    raise HandProtocolError(
                        f"hand speaks protocol {self.version_info.protocol} with {self.version_info.n_motors} "
                        f"motors; this host needs protocol {P.PROTOCOL_VERSION} with {P.N_MOTORS}")
                self.set_watchdog(self.watchdog_ms, link.safe_force_pct)
                if self.watchdog_ms and self._keepalive_on:
                    self._keepalive_thread = threading.Thread(target=self._keepalive, name="hand-keepalive",
                                                              daemon=True)
                    self._keepalive_thread.start()
        except BaseException:
            self._close_port()
            raise

    # ----------------------------------------------------------------------------------------
    # life cycle
    # ----------------------------------------------------------------------------------------
    def __enter__(self) -> "Hand":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.disconnect()

    def disconnect(self, safe: bool = True) -> None:
        """Leave the hand safe (streaming off, motion stopped, watchdog off) and close the port."""
        if self._closed:
            return
        self._stop_keepalive.set()
        if self._keepalive_thread is not None:
            self._keepalive_thread.join(timeout=2.0)
        try:
            if safe:
                for fn in (lambda: self.stream(0), self.stop, lambda: self.set_watchdog(0, self.link.safe_force_pct)):
                    try:
                        fn()
                    except (HandLinkError, HandProtocolError, HandCommandError):
                        pass  # best effort: a dead link cannot be made safe from here (the watchdog will)
        finally:
            self._close_port()

    def _close_port(self) -> None:
        self._closed = True
        self._stop_keepalive.set()
        try:
            self._ser.close()
        except Exception:  # pragma: no cover - closing a broken port
            pass

    @property
    def closed(self) -> bool:
        return self._closed

    def _keepalive_due(self) -> bool:
        return (self._keepalive_thread is not None and self.watchdog_ms > 0
                and time.monotonic() - self._last_io >= self.watchdog_ms / 3000.0)

    def _keepalive(self) -> None:
        period = self.watchdog_ms / 3000.0
        while not self._stop_keepalive.wait(period / 2):
            if not self._keepalive_due():
                continue
            try:
                self.ping()
            except (HandLinkError, HandProtocolError, HandCommandError):
                pass  # the next command will raise; the hand's watchdog makes it safe meanwhile

    # ----------------------------------------------------------------------------------------
    # transport
    # ----------------------------------------------------------------------------------------
    def _write(self, wire: bytes) -> None:
        try:
            self._ser.write(wire)
            self._ser.flush()
        except (serial.SerialException, OSError) as exc:
            raise HandLinkError(f"write to {self.port!r} failed: {exc}") from exc
        self.stats.sent += 1
        self.last_sent_at = time.perf_counter()
        self._last_io = time.monotonic()

    def _read_frames(self, deadline: float, stop_on_telemetry: bool = False):
        """Yield decoded non-telemetry frames until the deadline (or, with stop_on_telemetry, until
        a chunk brought telemetry). Telemetry goes to the queue; FrameErrors are counted and skipped."""
        while True:
            if stop_on_telemetry and self._telemetry:
                return
            now = time.monotonic()
            if now >= deadline:
                return
            try:
                waiting = self._ser.in_waiting
                chunk = self._ser.read(max(1, min(waiting, 4096)))
            except (serial.SerialException, OSError) as exc:
                raise HandLinkError(f"read from {self.port!r} failed: {exc}") from exc
            if not chunk:
                continue
            for item in self._reader.feed(chunk):
                if isinstance(item, FrameError):
                    self.stats.bad_frames += 1
                    continue
                if item.cmd == P.TELEMETRY:
                    try:
                        self._telemetry.append(P.Telemetry.unpack(item.seq, item.payload))
                        self.stats.telemetry += 1
                    except HandProtocolError:
                        self.stats.bad_frames += 1
                    continue
                yield item

    def _next_seq(self) -> int:
        self._seq = (self._seq + 1) & 0xFF
        return self._seq

    def transact(self, cmd: P.Command, payload: bytes = b"") -> bytes:
        """Send one command and return the data of its OK reply (after the status byte)."""
        cmd = P.Command(cmd)
        with self._lock:
            if self._closed:
                raise HandLinkError(f"hand port {self.port!r} is closed")
            seq = self._next_seq()
            frame = P.encode_frame(seq, int(cmd), payload)
            idempotent = cmd in P.IDEMPOTENT
            timeouts_left = self.retries if idempotent else 0
            naks_left = self.retries
            while True:
                wire = (b"\x00" + frame) if self._resync else frame
                self._resync = False
                self._write(wire)
                self.last_frame_bytes = len(wire)
                reply = self._await_reply(seq, cmd, time.monotonic() + self.timeout_s)
                if reply is None:
                    self.stats.timeouts += 1
                    self._resync = True
                    if timeouts_left > 0:
                        timeouts_left -= 1
                        self.stats.retries += 1
                        continue
                    if idempotent:
                        raise HandTimeoutError(
                            f"no reply from the hand on {self.port!r} to {cmd.name} (seq {seq}) within "
                            f"{self.timeout_s:g} s, {self.retries} retries")
                    raise HandTimeoutError(
                        f"no reply from the hand on {self.port!r} to {cmd.name} (seq {seq}) within "
                        f"{self.timeout_s:g} s; not retried because {cmd.name} is not idempotent - it may or may "
                        f"not have been applied: read status()")
                if reply.cmd == P.NAK:
                    # The hand saw a corrupted frame and executed nothing: re-sending is always safe.
                    self.stats.naks += 1
                    if naks_left > 0:
                        naks_left -= 1
                        continue
                    raise HandProtocolError(f"the hand reported a bad CRC for {cmd.name} {self.retries + 1} times")
                return self._check_status(cmd, reply)

    def _await_reply(self, seq: int, cmd: P.Command, deadline: float) -> P.Frame | None:
        for f in self._read_frames(deadline):
            if f.seq == seq and (f.cmd == (int(cmd) | P.REPLY_BIT) or f.cmd == P.NAK):
                if f.cmd == P.NAK and f.payload[1:2] not in (b"", bytes([int(cmd)])):
                    self.stats.stale += 1
                    continue
                return f
            self.stats.stale += 1
        return None

    def _check_status(self, cmd: P.Command, reply: P.Frame) -> bytes:
        if not reply.payload:
            raise HandProtocolError(f"reply to {cmd.name} has no status byte")
        status = reply.payload[0]
        if status == P.Status.OK:
            return reply.payload[1:]
        try:
            st = P.Status(status)
        except ValueError:
            raise HandProtocolError(f"reply to {cmd.name} has unknown status 0x{status:02X}") from None
        if st == P.Status.FAULT_LATCHED:
            raise HandFaultError(f"{cmd.name} refused: a fault is latched in the hand; clear_fault() first",
                                 status=st, command=cmd)
        if st == P.Status.OUT_OF_RANGE:
            raise HandRangeError(f"{cmd.name} refused: a value is out of range", status=st, command=cmd)
        raise HandCommandError(f"{cmd.name} refused by the hand: {st.name}", status=st, command=cmd)

    # ----------------------------------------------------------------------------------------
    # protocol commands
    # ----------------------------------------------------------------------------------------
    def ping(self, data: bytes = b"") -> float:
        """Round trip of one PING; returns the round-trip time in seconds."""
        if len(data) > 16:
            raise ValueError(f"ping data is at most 16 bytes, got {len(data)}")
        t0 = time.perf_counter()
        echo = self.transact(P.Command.PING, bytes(data))
        if echo != bytes(data):
            raise HandProtocolError(f"ping echo {echo!r} differs from {bytes(data)!r}")
        return time.perf_counter() - t0

    def version(self) -> P.VersionInfo:
        return P.VersionInfo.unpack(self.transact(P.Command.GET_VERSION))

    def set_positions(self, positions_pct: Sequence[float], mask: int = 0x3F) -> None:
        """Position control towards ``positions_pct`` (0 open … 100 % flexed), force caps unchanged."""
        self.transact(P.Command.SET_POSITIONS, P.pack_targets(positions_pct, mask, "positions"))

    def set_forces(self, forces_pct: Sequence[float], mask: int = 0x3F) -> None:
        """Force control: the masked motors flex until their tendon force is ``forces_pct``."""
        self.transact(P.Command.SET_FORCES, P.pack_targets(forces_pct, mask, "forces"))

    def set_both(self, positions_pct: Sequence[float], force_caps_pct: Sequence[float], mask: int = 0x3F) -> None:
        """Position control with a per-motor force cap, in one frame (one preshape)."""
        self.transact(P.Command.SET_BOTH, P.pack_both(positions_pct, force_caps_pct, mask))

    def read_positions(self) -> tuple[float, ...]:
        return P.unpack_six(self.transact(P.Command.READ_POSITIONS), "READ_POSITIONS")

    def read_forces(self) -> tuple[float, ...]:
        """Tendon forces in % of full scale (may exceed 100 % briefly)."""
        return P.unpack_six(self.transact(P.Command.READ_FORCES), "READ_FORCES")

    def read_all(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        d = self.transact(P.Command.READ_ALL)
        if len(d) != 24:
            raise HandProtocolError(f"READ_ALL reply carries {len(d)} data bytes, expected 24")
        return P.unpack_six(d[:12]), P.unpack_six(d[12:], "forces")

    def status(self) -> P.HandStatus:
        return P.HandStatus.unpack(self.transact(P.Command.READ_STATUS))

    def stop(self) -> None:
        """Every motor holds where it is now."""
        self.transact(P.Command.STOP)

    def clear_fault(self) -> P.Fault | int:
        """Clear a latched fault; returns the fault that was cleared (NONE if there was none)."""
        d = self.transact(P.Command.CLEAR_FAULT)
        if len(d) != 1:
            raise HandProtocolError(f"CLEAR_FAULT reply carries {len(d)} data bytes, expected 1")
        return P._enum(P.Fault, d[0])

    def set_watchdog(self, timeout_ms: int, safe_force_pct: float | None = None) -> None:
        """Link watchdog: silent for ``timeout_ms`` -> safe state and a latched fault (0 = off)."""
        sf = self.link.safe_force_pct if safe_force_pct is None else safe_force_pct
        self.transact(P.Command.SET_WATCHDOG, P.pack_watchdog(int(timeout_ms), sf))
        self.watchdog_ms = int(timeout_ms)

    def stream(self, rate_hz: int) -> None:
        """Ask for telemetry (positions and forces) at ``rate_hz`` (0 = off); see :meth:`telemetry`."""
        self.transact(P.Command.SET_STREAM, P.pack_stream(rate_hz))

    def telemetry(self, timeout_s: float = 1.0) -> P.Telemetry:
        """The next telemetry frame (oldest first); raises HandTimeoutError if none arrives."""
        deadline = time.monotonic() + timeout_s
        with self._lock:
            # A caller looping on telemetry() holds the lock nearly all the time (Python locks are
            # not fair), so the keep-alive ping is sent from here when it is due.
            while True:
                if self._keepalive_due():
                    self.ping()
                until = deadline
                if self._keepalive_thread is not None and self.watchdog_ms > 0:
                    until = min(deadline, self._last_io + self.watchdog_ms / 3000.0)
                for _ in self._read_frames(until, stop_on_telemetry=True):
                    self.stats.stale += 1  # a reply nobody waits for
                if self._telemetry or time.monotonic() >= deadline:
                    break
            if not self._telemetry:
                raise HandTimeoutError(f"no telemetry from {self.port!r} within {timeout_s:g} s (stream on?)")
            return self._telemetry.popleft()  # (receiving does not feed the hand's watchdog)

    def drain_telemetry(self) -> list[P.Telemetry]:
        with self._lock:
            out = list(self._telemetry)
            self._telemetry.clear()
            return out

    def sim_set_object(self, contact_pct: Sequence[float | None] | None, **kw: Any) -> None:
        """Simulator only: place an object in the hand (``None`` removes it). See pack_object()."""
        self.transact(P.Command.SIM_SET_OBJECT, b"" if contact_pct is None else P.pack_object(contact_pct, **kw))

    # ----------------------------------------------------------------------------------------
    # the grasps of the paper
    # ----------------------------------------------------------------------------------------
    def grasp(self, grasp: Any) -> GraspEntry:
        return self.grasps[grasp]

    def _caps(self, rotation_cap_pct: float) -> list[float]:
        return [self.link.preshape_force_pct] * (P.N_MOTORS - 1) + [rotation_cap_pct]

    def neutral(self) -> None:
        """The idle posture (all fingers 60 % in the default table)."""
        self.set_both(self.grasps.neutral_pct, self._caps(self.link.preshape_force_pct))
        self._last_targets = list(self.grasps.neutral_pct)

    def preshape(self, grasp: Any) -> GraspEntry:
        """Preshape for ``grasp`` ("PM", or a cvs.Grasp): one SET_BOTH frame, flexor forces capped."""
        e = self.grasps[grasp]
        self.set_both(e.preshape_pct, self._caps(e.force_pct[-1]))
        self._last_targets = list(e.preshape_pct)
        return e

    def close(self, grasp: Any) -> GraspEntry:
        """Grasp: the fingers taking part in ``grasp`` close under force control to its forces;
        the others (force 0) hold their preshape. (To close the *port*, use disconnect().)"""
        e = self.grasps[grasp]
        self.set_forces(e.force_pct, e.close_mask)
        return e

    def open(self) -> None:
        """Open the hand (release): position control to the table's open posture."""
        self.set_both(self.grasps.open_pct, self._caps(self.link.preshape_force_pct))
        self._last_targets = list(self.grasps.open_pct)

    def wait_settled(self, targets_pct: Sequence[float] | None = None, tolerance_pct: float | None = None,
                     timeout_s: float | None = None, poll_s: float = 0.01) -> float:
        """Poll positions until every motor is within tolerance of ``targets_pct`` (default: the
        last preshape's targets); returns the host time it took. Raises HandTimeoutError."""
        targets = list(targets_pct if targets_pct is not None else self._last_targets or [])
        if len(targets) != P.N_MOTORS:
            raise ValueError("wait_settled() needs six targets (or a preshape/neutral/open before it)")
        tol = self.link.position_tolerance_pct if tolerance_pct is None else tolerance_pct
        limit = self.link.settle_timeout_s if timeout_s is None else timeout_s
        t0 = time.monotonic()
        while True:
            pos = self.read_positions()
            if all(abs(p - t) <= tol for p, t in zip(pos, targets)):
                return time.monotonic() - t0
            if time.monotonic() - t0 > limit:
                far = ", ".join(f"{P.MOTOR_NAMES[i]} {p:.1f} % (target {t:.1f})"
                                for i, (p, t) in enumerate(zip(pos, targets)) if abs(p - t) > tol)
                raise HandTimeoutError(f"not within {tol:g} % of the targets after {limit:g} s: {far}")
            time.sleep(poll_s)

    _last_targets: list[float] | None = None
