"""Hand link benchmark: command round-trip latency over a pty and preshape time in simulator clock.

    PYTHONPATH=python python3 benchmarks/bench_hand.py [--n 300] [--json out.json]

Runs cvs-firmware-sim as its own process on a pseudo-terminal with the UART emulated at 115200
baud (10 bits per byte, both directions; a pty itself has no baud rate) and measures, for the
Hand driver and for a bare pyserial write/read-to-delimiter loop (the baseline) in the same run:
  * round-trip latency (median, p99) of PING, READ_STATUS and SET_BOTH (one preshape frame),
    next to the pure wire time of request + reply at 115200 baud;
  * the host time from calling preshape() to its last byte handed to the port;
then, in the simulator's own clock, the time from the preshape command to all six motors
within 2 % of their targets, for each of the nine grasps starting from neutral.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))

import serial  # noqa: E402

from cvs_embedded.hand import GRASP_NAMES, Command, Hand, Simulator  # noqa: E402
from cvs_embedded.hand import protocol as P  # noqa: E402

BAUD = 115200


def pct(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q / 100.0 * (len(s) - 1))))]


def wire_ms(n_bytes: int, baud: int = BAUD) -> float:
    return n_bytes * 10.0 / baud * 1e3


def raw_roundtrip(port: serial.Serial, frame: bytes) -> float:
    """Baseline: write one frame, read to the reply's delimiter with plain pyserial."""
    reader = P.FrameReader()
    t0 = time.perf_counter()
    port.write(frame)
    while True:
        chunk = port.read(max(1, port.in_waiting))
        for _ in reader.feed(chunk):
            return time.perf_counter() - t0


def bench_latency(url: str, n: int) -> list[dict]:
    rows = []
    both = P.pack_both([25, 25, 25, 25, 25, 85], [30, 30, 30, 30, 30, 35])
    cases = [("PING", Command.PING, b""), ("READ_STATUS", Command.READ_STATUS, b""),
             ("SET_BOTH (preshape)", Command.SET_BOTH, both)]
    reply_len = {Command.PING: 1, Command.READ_STATUS: 28, Command.SET_BOTH: 1}
    with Hand(url, keepalive=False, watchdog_ms=0) as hand:
        for name, cmd, payload in cases:
            for _ in range(20):
                hand.transact(cmd, payload)
            t = []
            for _ in range(n):
                t0 = time.perf_counter()
                hand.transact(cmd, payload)
                t.append(time.perf_counter() - t0)
            req = len(P.encode_frame(0, int(cmd), payload))
            rep = len(P.encode_frame(0, int(cmd) | 0x80, bytes(reply_len[cmd])))
            rows.append({"path": "Hand driver", "command": name, "median_ms": statistics.median(t) * 1e3,
                         "p99_ms": pct(t, 99) * 1e3, "wire_ms": wire_ms(req + rep), "bytes": req + rep})
    port = serial.serial_for_url(url, baudrate=BAUD, timeout=1.0)
    port.reset_input_buffer()
    port.write(b"\x00")
    for name, cmd, payload in cases:
        t = []
        for i in range(n + 20):
            dt = raw_roundtrip(port, P.encode_frame(i & 0xFF, int(cmd), payload))
            if i >= 20:
                t.append(dt)
        req = len(P.encode_frame(0, int(cmd), payload))
        rep = len(P.encode_frame(0, int(cmd) | 0x80, bytes(reply_len[cmd])))
        rows.append({"path": "raw pyserial", "command": name, "median_ms": statistics.median(t) * 1e3,
                     "p99_ms": pct(t, 99) * 1e3, "wire_ms": wire_ms(req + rep), "bytes": req + rep})
    port.close()
    return rows


def bench_send(url: str, n: int) -> dict:
    """Host time from preshape() being called to its last byte handed to the port."""
    t = []
    with Hand(url, keepalive=False, watchdog_ms=0) as hand:
        for i in range(n):
            g = GRASP_NAMES[i % len(GRASP_NAMES)]
            t0 = time.perf_counter()
            hand.preshape(g)
            t.append(hand.last_sent_at - t0)
        nbytes = hand.last_frame_bytes
    return {"median_ms": statistics.median(t) * 1e3, "p99_ms": pct(t, 99) * 1e3, "frame_bytes": nbytes,
            "wire_ms": wire_ms(nbytes)}


def bench_preshape(url: str, tol: float = 2.0) -> list[dict]:
    rows = []
    with Hand(url, keepalive=False, watchdog_ms=0) as hand:
        for g in GRASP_NAMES:
            hand.neutral()
            hand.wait_settled(tolerance_pct=0.5, timeout_s=10)
            hand.stream(200)
            hand.drain_telemetry()
            t0 = hand.telemetry().uptime_ms
            entry = hand.preshape(g)
            while True:
                tel = hand.telemetry()
                if all(abs(p - q) <= tol for p, q in zip(tel.positions, entry.preshape_pct)):
                    break
                if tel.uptime_ms - t0 > 5000:
                    raise RuntimeError(f"{g}: not within {tol} % after 5 s")
            hand.stream(0)
            move = max(abs(a - b) for a, b in zip(entry.preshape_pct, hand.grasps.neutral_pct))
            rows.append({"grasp": g, "sim_ms": tel.uptime_ms - t0, "largest_move_pct": move})
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=300, help="round trips per command (default 300)")
    ap.add_argument("--json", help="also write the results to this JSON file")
    ap.add_argument("--cpu", type=int, help="pin this process to one CPU")
    args = ap.parse_args()
    if args.cpu is not None and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {args.cpu})

    with Simulator(speed=1.0, baud=BAUD, seed=1) as sim:
        lat = bench_latency(sim.url, args.n)
        send = bench_send(sim.url, args.n)
    with Simulator(speed=1.0, baud=0, seed=1) as sim:
        unthrottled = bench_latency(sim.url, max(50, args.n // 3))
    with Simulator(speed=5.0, baud=BAUD, seed=1) as sim:
        pre = bench_preshape(sim.url)

    print(f"Hand link round trip over a pty, UART emulated at {BAUD} baud ({args.n} each)")
    print(f"{'path':14} {'command':20} {'bytes':>5} {'wire ms':>8} {'median ms':>10} {'p99 ms':>8} {'vs raw':>7}")
    raw = {r["command"]: r for r in lat if r["path"] == "raw pyserial"}
    for r in lat:
        ratio = r["median_ms"] / raw[r["command"]]["median_ms"]
        print(f"{r['path']:14} {r['command']:20} {r['bytes']:5d} {r['wire_ms']:8.2f} {r['median_ms']:10.2f} "
              f"{r['p99_ms']:8.2f} {ratio:7.2f}")
    print("\nSame, UART not throttled (pty + firmware 1 kHz loop + driver only)")
    for r in unthrottled:
        print(f"{r['path']:14} {r['command']:20} {r['bytes']:5d} {'-':>8} {r['median_ms']:10.2f} {r['p99_ms']:8.2f}")
    print(f"\npreshape() call to last byte handed to the port: median {send['median_ms']:.3f} ms, "
          f"p99 {send['p99_ms']:.3f} ms ({send['frame_bytes']} bytes; {send['wire_ms']:.2f} ms on a 115200 baud wire)")
    print("\nPreshape from neutral (60 %) to all motors within 2 %, simulator clock (5 ms telemetry resolution)")
    print(f"{'grasp':6} {'largest move %':>15} {'time ms':>8}")
    for r in pre:
        print(f"{r['grasp']:6} {r['largest_move_pct']:15.0f} {r['sim_ms']:8d}")
    print(f"median {statistics.median(r['sim_ms'] for r in pre):.0f} ms, max {max(r['sim_ms'] for r in pre)} ms")
    if args.json:
        Path(args.json).write_text(json.dumps({"latency": lat, "latency_unthrottled": unthrottled,
                                               "preshape_send": send, "preshape_settle": pre}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
