"""``cvs-embedded hand``: talk to a hand (or the simulator) for bench use."""
from __future__ import annotations

import argparse
import json
import sys
import time

from . import CliError

ACTIONS = ("status", "version", "ping", "neutral", "preshape", "close", "open", "stop", "clear-fault", "stream",
           "positions", "forces")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("hand", help="send one command to the hand and print the result",
                       description="Open the hand's serial link (any pyserial URL: /dev/ttyUSB0, a pty path, "
                                   "socket://host:port) and run one action. With --sim a simulator is started for "
                                   "the duration of the command.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--port", help="pyserial URL of the hand (default: [hand_link].port of the configuration)")
    where.add_argument("--sim", action="store_true", help="start cvs-firmware-sim on a pty and use it")
    p.add_argument("--config", help="TOML file overriding the defaults")
    p.add_argument("--wait", action="store_true", help="after neutral/preshape/open: wait until the fingers are "
                                                       "within tolerance and report the time")
    p.add_argument("--rate", type=int, default=20, help="stream: telemetry rate in Hz (default 20)")
    p.add_argument("--count", type=int, default=20, help="stream: frames to print (default 20, 0 = until Ctrl-C)")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")
    p.add_argument("action", choices=ACTIONS)
    p.add_argument("grasp", nargs="?", help="grasp for preshape/close: PL PM PS LL LM LS TM TS B")
    p.set_defaults(func=run)


def _flags(flags) -> str:
    names = [f.name for f in type(flags) if f.value and f in flags]
    return "|".join(names) if names else "-"


def _fmt6(values) -> str:
    return " ".join(f"{v:6.2f}" for v in values)


def run(args: argparse.Namespace) -> int:
    from ..config import load_config
    from ..hand import GRASP_NAMES, Hand, HandError, Simulator

    if args.action in ("preshape", "close"):
        if not args.grasp:
            raise CliError(f"'{args.action}' needs a grasp: one of {' '.join(GRASP_NAMES)}")
        if args.grasp not in GRASP_NAMES:
            raise CliError(f"unknown grasp {args.grasp!r}; expected one of {' '.join(GRASP_NAMES)}")
    elif args.grasp:
        raise CliError(f"'{args.action}' takes no grasp argument")
    cfg = load_config(args.config)
    sim = Simulator() if args.sim else None
    port = sim.url if sim else (args.port or cfg.hand_link.port)
    try:
        with Hand(port, config=cfg) as hand:
            return _act(hand, args)
    except HandError as exc:
        raise CliError(str(exc)) from None
    finally:
        if sim:
            sim.stop()


def _act(hand, args) -> int:
    a = args.action
    out: dict = {"port": hand.port, "action": a}
    if a == "status":
        st = hand.status()
        pos, forces = hand.read_all()
        out.update(fault=getattr(st.fault, "name", st.fault), flags=_flags(st.flags),
                   modes=[getattr(m, "name", m) for m in st.modes], at_target=st.at_target, contact=st.contact,
                   object=_flags(st.object_flags), uptime_ms=st.uptime_ms, watchdog_ms=st.watchdog_ms,
                   applied=st.applied, rx_ok=st.rx_ok, rx_errors=st.rx_errors, duplicates=st.duplicates,
                   positions_pct=pos, forces_pct=forces)
        if not args.json:
            print(f"fault      {out['fault']}\nflags      {out['flags']}\nmodes      {' '.join(out['modes'])}\n"
                  f"positions  {_fmt6(pos)} %\nforces     {_fmt6(forces)} %\nuptime     {st.uptime_ms} ms\n"
                  f"watchdog   {st.watchdog_ms} ms\nframes     {st.rx_ok} ok, {st.rx_errors} bad, "
                  f"{st.duplicates} duplicates, {st.applied} applied")
    elif a == "version":
        v = hand.version()
        out.update(protocol=v.protocol, firmware=".".join(map(str, v.firmware)), model=v.model,
                   motors=v.n_motors, control_hz=v.control_hz)
        if not args.json:
            print(f"{v.model} firmware {out['firmware']}, protocol {v.protocol}, {v.n_motors} motors, "
                  f"control loop {v.control_hz} Hz")
    elif a == "ping":
        rtts = sorted(hand.ping() for _ in range(20))
        out.update(median_ms=rtts[10] * 1e3, max_ms=rtts[-1] * 1e3)
        if not args.json:
            print(f"20 pings: median {out['median_ms']:.2f} ms, max {out['max_ms']:.2f} ms")
    elif a in ("neutral", "preshape", "open"):
        if a == "preshape":
            e = hand.preshape(args.grasp)
            out["targets_pct"] = e.preshape_pct
        else:
            getattr(hand, a)()
        if args.wait:
            out["settled_s"] = hand.wait_settled()
        out["positions_pct"] = hand.read_positions()
        if not args.json:
            extra = f" (settled in {out['settled_s']:.2f} s)" if args.wait else ""
            print(f"{a} {args.grasp or ''}".strip() + f"{extra}\npositions  {_fmt6(out['positions_pct'])} %")
    elif a == "close":
        e = hand.close(args.grasp)
        time.sleep(0.5 if not args.wait else 1.5)
        pos, forces = hand.read_all()
        out.update(force_targets_pct=e.force_pct, positions_pct=pos, forces_pct=forces)
        if not args.json:
            print(f"close {args.grasp}\npositions  {_fmt6(pos)} %\nforces     {_fmt6(forces)} %")
    elif a == "stop":
        hand.stop()
        if not args.json:
            print("stopped: every motor holds its position")
    elif a == "clear-fault":
        f = hand.clear_fault()
        out["cleared"] = getattr(f, "name", f)
        if not args.json:
            print(f"cleared fault: {out['cleared']}")
    elif a in ("positions", "forces"):
        vals = hand.read_positions() if a == "positions" else hand.read_forces()
        out[f"{a}_pct"] = vals
        if not args.json:
            print(f"{a:10} {_fmt6(vals)} %")
    elif a == "stream":
        if not 1 <= args.rate <= 200:
            raise CliError(f"--rate must be 1..200 Hz, got {args.rate}")
        hand.stream(args.rate)
        frames = []
        n = 0
        try:
            while args.count == 0 or n < args.count:
                t = hand.telemetry(timeout_s=2.0)
                n += 1
                if args.json:
                    frames.append({"uptime_ms": t.uptime_ms, "positions_pct": t.positions, "forces_pct": t.forces})
                else:
                    print(f"{t.uptime_ms:9d} ms  pos {_fmt6(t.positions)}  force {_fmt6(t.forces)}", flush=True)
        except KeyboardInterrupt:
            pass
        finally:
            hand.stream(0)
        out["frames"] = frames
    if args.json:
        json.dump(out, sys.stdout, default=str)
        print()
    return 0
