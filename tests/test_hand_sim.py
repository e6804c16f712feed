"""The host driver against the firmware simulator running as its own process on a real pty."""
from __future__ import annotations

import os
import random
import struct
import subprocess
import time

import pytest
import serial

from cvs_embedded.hand import (
    Command,
    Fault,
    Hand,
    HandFaultError,
    HandLinkError,
    HandRangeError,
    HandTimeoutError,
    Mode,
    ObjectFlag,
    Simulator,
    StatusFlag,
    find_simulator,
)
from cvs_embedded.hand import protocol as P
from cvs_embedded.config import default_config

SPEED = 4.0  # simulated seconds per wall second for the physics tests


@pytest.fixture
def sim():
    with Simulator(speed=1.0, seed=3) as s:
        yield s


@pytest.fixture
def fast_sim():
    with Simulator(speed=SPEED, seed=4) as s:
        yield s


def raw_port(url: str) -> serial.Serial:
    s = serial.serial_for_url(url, baudrate=115200, timeout=0.05)
    s.reset_input_buffer()
    return s


def read_frames(port: serial.Serial, quiet_s: float = 0.15, limit_s: float = 3.0) -> list:
    """Everything the hand sends until it has been quiet for quiet_s."""
    reader = P.FrameReader()
    out = []
    t_end = time.monotonic() + limit_s
    last = time.monotonic()
    while time.monotonic() < t_end and time.monotonic() - last < quiet_s:
        chunk = port.read(max(1, port.in_waiting))
        if chunk:
            last = time.monotonic()
            out += list(reader.feed(chunk))
    return out


def sim_seconds(hand: Hand, seconds: float) -> None:
    """Let `seconds` of simulated time pass (the simulator may run faster than real time)."""
    t0 = hand.status().uptime_ms
    while hand.status().uptime_ms - t0 < seconds * 1000:
        time.sleep(0.01)


def test_the_simulator_binary_is_found_and_announces_a_pty(sim):
    assert find_simulator().is_file()
    assert sim.url.startswith("/dev/pts/") and os.path.exists(sim.url)
    assert sim.alive


def test_every_command_over_the_pty(sim):
    with Hand(sim.url, keepalive=False) as h:
        assert h.ping(b"\x00hello\x00") > 0
        v = h.version()
        assert (v.protocol, v.n_motors, v.control_hz, v.model) == (1, 6, 1000, "CVS-SIM")
        st0 = h.status()
        r0 = h.stats.retries
        h.set_positions([30, 30, 30, 30, 30, 30])
        h.set_forces([0, 10, 0, 0, 0, 0], mask=0b10)
        h.set_both([20] * 6, [40] * 6)
        pos = h.read_positions()
        forces = h.read_forces()
        pos2, forces2 = h.read_all()
        assert len(pos) == len(forces) == len(pos2) == len(forces2) == 6
        assert all(0 <= p <= 100 for p in pos) and all(f >= 0 for f in forces)
        h.stop()
        assert h.status().modes == (Mode.HOLD,) * 6
        assert h.clear_fault() == Fault.NONE
        h.set_watchdog(1000, 25.0)
        st = h.status()
        assert st.watchdog_ms == 1000 and st.safe_force_pct == 25.0 and st.flags & StatusFlag.WATCHDOG
        h.stream(100)
        t = [h.telemetry(timeout_s=1.0) for _ in range(5)]
        assert all(len(x.positions) == 6 for x in t)
        assert [(b.seq - a.seq) & 0xFF for a, b in zip(t, t[1:])] == [1, 1, 1, 1]
        assert 35 <= t[-1].uptime_ms - t[0].uptime_ms <= 45  # 100 Hz
        h.stream(0)
        h.sim_set_object([40, 40, 40, 40, 40, None], mass_g=200)
        assert h.status().object_flags & ObjectFlag.PRESENT
        h.sim_set_object(None)
        st1 = h.status()
        # every state-changing command applied exactly once, even if a slow reply made the host
        # retry: each retry is answered from the hand's reply cache instead
        assert st1.applied - st0.applied == 10, (st0, st1, h.stats)
        assert st1.duplicates - st0.duplicates == h.stats.retries - r0, (st1, h.stats)
        assert st1.rx_errors == 0, (st1, h.stats)


def test_out_of_range_values_are_refused_by_the_hand(sim):
    with Hand(sim.url, keepalive=False) as h:
        before = h.status().applied
        with pytest.raises(HandRangeError):  # the host codec checks too; bypass it
            h.transact(Command.SET_POSITIONS, b"\x3f" + struct.pack("<6H", 0, 0, 0, 0, 0, 10001))
        with pytest.raises(ValueError, match="out of range"):
            h.set_positions([0, 0, 0, 0, 0, 101])
        assert h.status().applied == before


@pytest.mark.parametrize("grasp", ["PL", "PM", "PS", "LL", "LM", "LS", "TM", "TS", "B"])
def test_preshape_reaches_its_targets_within_tolerance_and_time(fast_sim, grasp):
    with Hand(fast_sim.url, keepalive=False, watchdog_ms=0) as h:
        h.neutral()
        h.wait_settled(tolerance_pct=2.0, timeout_s=3.0)
        t0 = h.status().uptime_ms
        entry = h.preshape(grasp)
        h.wait_settled(tolerance_pct=2.0, timeout_s=3.0, poll_s=0.002)
        elapsed_sim_s = (h.status().uptime_ms - t0) / 1000.0
        assert elapsed_sim_s < 1.5, f"{grasp}: {elapsed_sim_s:.3f} s of simulated time"
        pos = h.read_positions()
        assert all(abs(p - t) <= 2.0 for p, t in zip(pos, entry.preshape_pct))


def test_force_control_holds_the_commanded_force_on_an_object(fast_sim):
    with Hand(fast_sim.url, keepalive=False, watchdog_ms=0) as h:
        h.preshape("PM")
        h.wait_settled(timeout_s=3.0)
        h.sim_set_object([40, 45, 45, 45, 45, None], stiffness_n_per_pct=3.0, mass_g=550, friction=0.8)
        entry = h.close("PM")
        sim_seconds(h, 1.5)
        for _ in range(10):
            forces = h.read_forces()
            for i in range(5):
                assert forces[i] == pytest.approx(entry.force_pct[i], abs=3.0), (i, forces)
            time.sleep(0.02)
        st = h.status()
        assert st.contact & 0b11111 == 0b11111
        assert st.modes[:5] == (Mode.FORCE,) * 5 and st.modes[5] == Mode.POSITION
        assert st.object_flags & ObjectFlag.LIFTED and not st.object_flags & ObjectFlag.DROPPED
        pos = h.read_positions()
        assert all(40 < p < 75 for p in pos[:5])  # stopped by the object, not by the end stop


def test_too_little_force_lets_a_heavy_object_slip_and_drop(fast_sim):
    with Hand(fast_sim.url, keepalive=False, watchdog_ms=0) as h:
        h.preshape("B")
        h.wait_settled(timeout_s=3.0)
        h.sim_set_object([60, 65, None, None, None, None], stiffness_n_per_pct=3.0, mass_g=2000, friction=0.5)
        h.close("B")
        sim_seconds(h, 2.0)
        st = h.status()
        assert st.object_flags & ObjectFlag.DROPPED


def test_the_watchdog_trips_goes_safe_and_latches(sim):
    with Hand(sim.url, watchdog_ms=200, keepalive=False) as h:
        h.sim_set_object([40, 40, 40, 40, 40, None], stiffness_n_per_pct=3.0)
        h.set_forces([60, 60, 60, 60, 60, 0], mask=0x1F)
        time.sleep(0.6)  # the host falls silent
        st = h.status()
        assert st.fault == Fault.WATCHDOG and st.fault_latched
        assert st.modes == (Mode.SAFE,) * 6
        forces = h.read_forces()
        assert max(forces[:5]) <= 20.0 + 3.0  # held with the force capped at safe_force_pct
        with pytest.raises(HandFaultError, match="clear_fault"):
            h.preshape("PM")
        time.sleep(0.3)
        assert h.status().fault == Fault.WATCHDOG  # still latched although traffic resumed
        assert h.clear_fault() == Fault.WATCHDOG
        assert h.status().fault == Fault.NONE
        h.preshape("PM")


def test_keepalive_keeps_the_watchdog_quiet_while_the_host_is_idle(sim):
    with Hand(sim.url, watchdog_ms=400, keepalive=True) as h:
        time.sleep(1.0)
        st = h.status()
        assert st.fault == Fault.NONE and st.watchdog_ms == 400


def test_a_retried_frame_is_answered_again_but_applied_once(sim):
    with Hand(sim.url, keepalive=False, watchdog_ms=0) as h:
        before = h.status()
        port = raw_port(sim.url)
        frame = P.encode_frame(0x5A, Command.SET_POSITIONS, P.pack_targets([33] * 6))
        port.write(b"\x00" + frame)
        first = read_frames(port)
        port.write(frame)  # the retry of a host that lost the reply
        second = read_frames(port)
        port.close()
        assert len(first) == len(second) == 1 and first == second
        assert first[0].seq == 0x5A and first[0].status == P.Status.OK
        after = h.status()
        assert after.applied - before.applied == 1
        assert after.duplicates - before.duplicates == 1


def test_corrupt_truncated_oversized_and_random_streams_never_apply_anything(sim):
    rng = random.Random(11)
    with Hand(sim.url, keepalive=False, watchdog_ms=0) as h:
        before = h.status()
        port = raw_port(sim.url)
        good = P.encode_frame(0x10, Command.SET_POSITIONS, P.pack_targets([90] * 6))
        body = bytearray(P.cobs_decode(good[:-1]))
        body[7] ^= 0x20
        corrupt = P.cobs_encode(bytes(body)) + b"\x00"
        truncated = good[:-4] + b"\x00"
        oversized = bytes(rng.randrange(1, 256) for _ in range(500)) + b"\x00"
        port.write(b"\x00" + corrupt)
        naks = read_frames(port)
        assert [(f.cmd, f.seq, f.payload) for f in naks] == [(P.NAK, 0x10, bytes([P.Status.BAD_CRC, 0x10]))]
        port.write(truncated + oversized)
        assert read_frames(port) == []
        for _ in range(20):  # random bytes, in bursts
            port.write(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 2000))))
            time.sleep(0.01)
        port.write(b"\x00")
        read_frames(port)
        port.close()
        assert sim.alive
        after = h.status()
        assert after.applied == before.applied
        assert after.rx_errors > before.rx_errors
        assert max(abs(p - q) for p, q in zip(h.read_positions(), h.read_positions())) < 1.0
        assert h.ping(b"ok") > 0  # and it still answers


def test_no_reply_times_out_with_retries_only_for_idempotent_commands():
    master, slave = os.openpty()  # a port nobody answers on
    try:
        h = Hand(os.ttyname(slave), configure=False, timeout_s=0.05, retries=2)
        with pytest.raises(HandTimeoutError, match="2 retries"):
            h.ping()
        assert h.stats.sent == 3 and h.stats.retries == 2
        with pytest.raises(HandTimeoutError, match="not idempotent"):
            h.clear_fault()
        assert h.stats.sent == 4  # CLEAR_FAULT was sent once, never retried
        h.disconnect(safe=False)
        with pytest.raises(HandLinkError, match="closed"):
            h.ping()
    finally:
        os.close(master)
        os.close(slave)


def test_a_port_that_does_not_exist_is_a_link_error():
    with pytest.raises(HandLinkError, match="cannot open hand port '/dev/does-not-exist'"):
        Hand("/dev/does-not-exist")


def test_leaving_the_context_leaves_the_hand_safe(sim):
    with Hand(sim.url, watchdog_ms=300) as h:
        h.stream(50)
        h.set_positions([80] * 6)
    with Hand(sim.url, watchdog_ms=0, configure=False) as h2:
        st = h2.status()
        assert st.modes == (Mode.HOLD,) * 6  # stopped where it was
        assert st.watchdog_ms == 0 and not st.flags & StatusFlag.STREAMING
        assert st.fault == Fault.NONE
        p1 = h2.read_positions()
        time.sleep(0.3)
        assert max(abs(a - b) for a, b in zip(p1, h2.read_positions())) < 1.0


def test_tcp_transport():
    with Simulator("tcp", speed=1.0) as s:
        assert s.url.startswith("socket://127.0.0.1:")
        with Hand(s.url, keepalive=False) as h:
            assert h.version().model == "CVS-SIM"
            h.neutral()
            assert h.status().modes == (Mode.POSITION,) * 6


def test_stdio_transport():
    p = subprocess.Popen([str(find_simulator()), "--stdio", "--baud", "0"], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        out, err = p.communicate(P.encode_frame(7, Command.PING, b"hi") + P.encode_frame(8, Command.GET_VERSION),
                                 timeout=10)
    finally:
        if p.poll() is None:
            p.kill()
    frames = list(P.FrameReader().feed(out))
    assert [(f.seq, f.cmd, f.payload[:3]) for f in frames] == [(7, 0x81, b"\x00hi"), (8, 0x82, b"\x00\x01\x00")]
    assert err.decode().startswith("STDIO")


def test_grasp_table_drives_the_hand(sim):
    with Hand(sim.url, keepalive=False) as h:
        assert h.grasps is default_config().grasps
        e = h.preshape("TS")
        assert h.status().modes == (Mode.POSITION,) * 6
        h.close("TS")
        modes = h.status().modes
        assert modes == tuple(Mode.FORCE if e.force_pct[i] > 0 and i < 5 else Mode.POSITION for i in range(6))
        with pytest.raises(ValueError, match="unknown grasp"):
            h.preshape("ZZ")


def test_telemetry_returns_each_frame_as_it_arrives(sim):
    with Hand(sim.url, keepalive=False) as h:
        h.stream(100)
        first = h.telemetry(timeout_s=1.0)
        for _ in range(10):
            t = h.telemetry(timeout_s=1.0)
            assert len(h.drain_telemetry()) <= 3  # no backlog: the call did not sit out its timeout
        assert t.uptime_ms - first.uptime_ms < 300
        h.stream(0)
        time.sleep(0.1)
        h.drain_telemetry()
        h.ping()
        h.drain_telemetry()
        with pytest.raises(HandTimeoutError, match="no telemetry"):
            h.telemetry(timeout_s=0.2)


def test_keepalive_runs_while_the_host_only_reads_telemetry(sim):
    with Hand(sim.url, watchdog_ms=400, keepalive=True) as h:
        h.stream(50)
        t_end = time.monotonic() + 1.0
        while time.monotonic() < t_end:
            h.telemetry(timeout_s=1.0)
        assert h.status().fault == Fault.NONE


def test_waiting_for_telemetry_that_never_comes_keeps_the_link_alive(sim):
    with Hand(sim.url, watchdog_ms=300, keepalive=True) as h:
        with pytest.raises(HandTimeoutError):
            h.telemetry(timeout_s=1.0)  # streaming is off: nothing arrives for a whole second
        assert h.status().fault == Fault.NONE


def test_hand_model_parameters_are_configurable():
    def close_time_s(params):
        with Simulator(speed=SPEED, params=params) as s, Hand(s.url, keepalive=False, watchdog_ms=0) as h:
            t0 = h.status().uptime_ms
            h.set_positions([90] * 6)
            h.wait_settled([90] * 6, tolerance_pct=2.0, timeout_s=5.0, poll_s=0.002)
            return (h.status().uptime_ms - t0) / 1000.0

    default = close_time_s(None)
    slow = close_time_s({"flexor.no_load_speed_pct_s": 60.0, "rotation.no_load_speed_pct_s": 40.0})
    assert 0.4 < default < 2.0  # 0 -> 90 %: the thumb rotation (90 %/s) is the slowest motor
    assert slow > 1.5 * default


def test_an_unknown_parameter_is_refused_with_its_name():
    with pytest.raises(RuntimeError, match="flexor.speed=1.0"):
        Simulator(params={"flexor.speed": 1.0})


def test_a_simulator_that_dies_is_a_link_error_not_a_hang():
    s = Simulator(speed=1.0)
    h = Hand(s.url, keepalive=False, watchdog_ms=0, timeout_s=0.05, retries=1)
    try:
        assert h.ping() > 0
        s.stop()
        t0 = time.monotonic()
        with pytest.raises(HandLinkError):  # HandTimeoutError or an I/O error, both link errors
            h.status()
        assert time.monotonic() - t0 < 2.0
    finally:
        h.disconnect(safe=False)
        s.stop()
