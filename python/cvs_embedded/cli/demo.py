"""``cvs-embedded demo``: the paper's reach, pick up and place experiment, closed loop, simulated.

Virtual subjects, a simulated scene and ultrasound, and the firmware simulator as its own process on
a pseudo-terminal, all through the real code paths (core, controller, protocol, driver).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from . import CliError


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def _count(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {v}")
    return v


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the paper's reach-pick-place experiment closed-loop in simulation",
                       description="Virtual subjects aim at the 18 objects of the paper's Table 2, trigger with "
                                   "their extensors and close with their flexors; the controller estimates the "
                                   "grasp and drives the firmware simulator over a pty. Prints per-subject and "
                                   "overall results next to the paper's and writes plots.")
    p.add_argument("--subjects", type=_count, default=2, help="number of virtual subjects (default 2; the paper: 13)")
    p.add_argument("--blocks", default="A1", help="comma-separated target locations A1 (0.30 m), A2 (0.45 m); "
                                                  "one block of 18 trials each (default A1; the paper: A1,A2)")
    p.add_argument("--trials", type=_count, help="objects per block (default: all 18)")
    p.add_argument("--full", action="store_true", help="the paper's size: 13 subjects, blocks A1,A2")
    p.add_argument("--mode", choices=("rolling", "paper", "both"), default=None,
                   help="estimation mode (default from [control] mode: rolling); 'both' runs each")
    p.add_argument("--speed", type=_positive, default=10.0, help="simulation speed vs real time (default 10)")
    p.add_argument("--scene", choices=("sim3d", "synthetic"), default="sim3d",
                   help="sim3d: the accuracy study's 3-D scenes and SRF04 model (default); "
                        "synthetic: flat shaded silhouettes (faster)")
    p.add_argument("--condition", default="plain", help="sim3d scene condition: plain, textured, clutter, dim")
    p.add_argument("--camera-size", default="640x480", metavar="WxH",
                   help="camera resolution (default 640x480; 320x240 is the embedded profile)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default="cvs-demo", help="directory for plots and results.json (default ./cvs-demo)")
    p.add_argument("--no-plots", action="store_true")
    p.add_argument("--config", help="TOML file overriding the defaults")
    p.add_argument("--quiet", action="store_true", help="no per-trial progress lines")
    p.set_defaults(func=run)


def _progress_line(r) -> str:
    est = r.estimated or "-"
    mark = "ok " if r.estimate_ok else ("~ok" if r.functional_ok else "x  ")
    held = "held" if r.accomplished else f"FAIL ({r.failure})"
    lat = "" if r.latency_s is None else f"  trig->preshape {1e3 * r.latency_s:7.1f} ms"
    t = "" if r.time_s != r.time_s else f"{r.time_s:5.1f} s"
    return (f"  {r.subject} blk {r.block} #{r.trial:<2} {r.object:<18} {r.expected:>2} -> {est:<2} {mark} "
            f"{t:>7}{lat}  {held}")


def run(args: argparse.Namespace) -> int:
    from ..config import load_config
    from ..demo import format_table, run_experiment, summarise, write_plots
    from ..hand import Hand, Simulator
    from ..io.scene_sim import table2_objects
    from ..io.virtual_user import virtual_subjects

    cfg = load_config(args.config)
    blocks = ("A1", "A2") if args.full else tuple(b.strip().upper() for b in args.blocks.split(",") if b.strip())
    for b in blocks:
        if b not in ("A1", "A2"):
            raise CliError(f"--blocks: unknown location {b!r}; expected A1 and/or A2")
    n_subj = 13 if args.full else args.subjects
    objs = table2_objects()
    if args.trials:
        objs = objs[: min(args.trials, len(objs))]
    modes = ("rolling", "paper") if args.mode == "both" else ((args.mode or cfg.control.mode),)
    subjects = virtual_subjects(n_subj, seed=args.seed)
    out = Path(args.out)
    report: dict = {"scene": args.scene, "condition": args.condition, "subjects": n_subj, "blocks": list(blocks), "objects": len(objs), "speed": args.speed,
                    "seed": args.seed, "modes": {}}
    try:
        sim = Simulator(speed=args.speed, seed=args.seed)
    except FileNotFoundError as exc:
        raise CliError(str(exc)) from None
    try:
        w, h = (int(v) for v in args.camera_size.lower().split("x"))
    except ValueError:
        raise CliError(f"--camera-size: expected WxH, e.g. 640x480, got {args.camera_size!r}") from None
    n_total = n_subj * len(blocks) * len(objs)
    with sim:
        # the hand's watchdog runs on the simulator's (sped-up) clock: keep it off in a sped-up run
        # a shared 2-core machine can be slow to schedule the simulator: allow 0.5 s per reply
        with Hand(sim.url, config=cfg, watchdog_ms=0 if args.speed > 1 else None,
                  timeout_s=max(0.5, cfg.hand_link.timeout_s)) as hand:
            v = hand.version_info
            print(f"firmware simulator {sim.url} (pid {sim.proc.pid}): {v.model} firmware "
                  f"{'.'.join(map(str, v.firmware))}, protocol {v.protocol}; speed x{args.speed:g}")
            for mode in modes:
                print(f"\n== {mode} mode: {n_subj} subjects x {len(blocks)} block(s) x {len(objs)} objects "
                      f"= {n_total} trials ==")
                t0 = time.monotonic()
                done = [0]

                def progress(r, _d=done):
                    _d[0] += 1
                    if not args.quiet:
                        print(f"[{_d[0]:>3}/{n_total}]" + _progress_line(r), flush=True)

                results = run_experiment(subjects=subjects, blocks=blocks, objects=objs, mode=mode, config=cfg,
                                         hand=hand, speed=args.speed, seed=args.seed, progress=progress,
                                         scene=args.scene, condition=args.condition, camera_size=(w, h))
                summary = summarise(results)
                print()
                print(format_table(summary, mode))
                print(f"({time.monotonic() - t0:.0f} s wall)")
                entry = {"summary": summary, "trials": [r.__dict__ for r in results]}
                if not args.no_plots:
                    entry["plots"] = write_plots(results, summary, out, mode)
                    print("plots: " + ", ".join(entry["plots"]))
                report["modes"][mode] = entry
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(report, indent=1, default=str))
    print(f"results: {out / 'results.json'}")
    sys.stdout.flush()
    return 0
