"""``cvs-embedded hand-sim``: run the hand firmware simulator (cvs-firmware-sim)."""
from __future__ import annotations

import argparse
import subprocess
import sys

from . import CliError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("hand-sim", help="run the hand firmware simulator on a pty, a TCP port or stdio",
                       description="Run cvs-firmware-sim: the hand's embedded controller (HLHC and six LLMCs) with "
                                   "a CyberHand-like hand and object model. It prints where it listens "
                                   "('PTY /dev/pts/N' or 'TCP 127.0.0.1:PORT'); point 'cvs-embedded hand --port' or "
                                   "cvs_embedded.hand.Hand at it. See docs/protocol.md.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--pty", action="store_true", help="serve on a new pseudo-terminal (default)")
    where.add_argument("--tcp", type=int, metavar="PORT", help="serve on 127.0.0.1:PORT (0 = any free port)")
    where.add_argument("--stdio", action="store_true", help="serve on stdin/stdout (announcement on stderr)")
    p.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall-clock second (default 1)")
    p.add_argument("--seed", type=int, default=1, help="seed of the sensor noise (default 1)")
    p.add_argument("--baud", type=int, default=115200,
                   help="emulated UART rate in both directions; 0 = unthrottled (default 115200)")
    p.add_argument("--watchdog-ms", type=int, default=0, help="link watchdog at power-up, 0 = off until the host "
                                                             "sets it (default 0)")
    p.add_argument("--object", metavar="CONTACT:MASS_G[:STIFFNESS[:FRICTION]]",
                   help="an object in the hand: the five fingers touch it at CONTACT %% flexion")
    p.add_argument("--duration", type=float, help="exit after this many simulated seconds")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="set a hand-model parameter or LLMC gain (repeatable); --list-params shows them")
    p.add_argument("--list-params", action="store_true", help="print every parameter with its value and exit")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..hand.sim import find_simulator

    try:
        binary = find_simulator()
    except FileNotFoundError as exc:
        raise CliError(str(exc)) from None
    if not 0.01 <= args.speed <= 1000:
        raise CliError(f"--speed must be in [0.01, 1000], got {args.speed}")
    cmd = [str(binary)]
    if args.tcp is not None:
        cmd += ["--tcp", str(args.tcp)]
    elif args.stdio:
        cmd += ["--stdio"]
    else:
        cmd += ["--pty"]
    cmd += ["--speed", repr(args.speed), "--seed", str(args.seed), "--baud", str(args.baud),
            "--watchdog-ms", str(args.watchdog_ms)]
    if args.object:
        cmd += ["--object", args.object]
    if args.duration is not None:
        cmd += ["--duration", repr(args.duration)]
    for kv in args.param:
        cmd += ["--param", kv]
    if args.list_params:
        cmd = [str(binary), "--list-params"]
    sys.stdout.flush()
    proc = subprocess.Popen(cmd)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        proc.terminate()
        proc.wait()
        return 130
