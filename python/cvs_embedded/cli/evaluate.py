"""``cvs-embedded evaluate``: the paper's accuracy study on simulated scenes.

18 objects x 2 distances x K trials x 10 frames (the paper's protocol), rendered in 3-D with the
scene and sensor models of :mod:`cvs_embedded.sim`, measured by :class:`cvs_embedded.Vision`;
prints the three accuracies of the paper per distance and condition, the confusion matrix and
the size errors, and writes results.json and PNG plots.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

from . import CliError


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {v}")
    return v


def _conditions(text: str) -> tuple[str, ...]:
    from ..sim.trials import CONDITIONS

    if text.strip() == "all":
        return CONDITIONS
    items = tuple(t.strip() for t in text.split(",") if t.strip())
    if not items:
        raise argparse.ArgumentTypeError("expected a comma-separated list of conditions")
    for c in items:
        if c not in CONDITIONS:
            raise argparse.ArgumentTypeError(f"unknown condition {c!r}; expected some of {','.join(CONDITIONS)} or all")
    return items


def _distances(text: str) -> tuple[float, ...]:
    out = []
    for t in text.split(","):
        try:
            v = float(t)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected distances in metres like 0.3,0.5, got {text!r}") from None
        if not math.isfinite(v) or not 0.05 <= v <= 0.75:
            raise argparse.ArgumentTypeError(f"distance {t.strip()} m is outside the workspace (0.05 to 0.75 m)")
        out.append(v)
    return tuple(out)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="run the paper's accuracy study on simulated 3-D scenes",
                       description="Render the paper's experiment (Table 2 objects at 0.30 and 0.50 m, ten frames "
                                   "per trial, median per trial) and report the vision system's accuracy next "
                                   "to the paper's 84 / 90 / 93 %.")
    p.add_argument("--trials", type=_positive_int, default=5, help="trials per object and distance (default 5)")
    p.add_argument("--conditions", type=_conditions, default=("plain",),
                   help="comma-separated: plain, textured, clutter, dim, or 'all' (default plain)")
    p.add_argument("--distances", type=_distances, default=(0.30, 0.50),
                   help="comma-separated distances in metres (default 0.3,0.5)")
    p.add_argument("--objects", choices=("table2", "extra", "all"), default="table2",
                   help="Table 2's 18 objects, the extra objects, or both (default table2)")
    p.add_argument("--only", default="", metavar="NAMES",
                   help="comma-separated object names or keys to restrict the study to (e.g. pen,rubber-1)")
    p.add_argument("--ultrasound", choices=("srf04", "ideal"), default="srf04",
                   help="simulated SRF04 readings or the ideal distance (default srf04)")
    p.add_argument("--srf04-offset", type=float, default=None, metavar="METRES",
                   help="correct every SRF04 reading to (reading - METRES) / SCALE (default: calibrate the "
                        "simulated ranger first, as a lab would; 0 = raw readings)")
    p.add_argument("--srf04-scale", type=float, default=None, metavar="SCALE",
                   help="the calibration's scale, with --srf04-offset (default 1)")
    p.add_argument("--srf04-calibration", choices=("can", "plate"), default="can",
                   help="what the ranger is calibrated on: a standing 7 cm cylinder, whose echo is as weak as "
                        "the graspable objects', or a flat 20 x 30 cm plate (default can)")
    p.add_argument("--jpeg", type=int, metavar="QUALITY", help="JPEG-compress every frame at this quality (5-100)")
    p.add_argument("--frames", type=_positive_int, default=10, help="frames per trial (default 10, as in the paper)")
    p.add_argument("--backend", choices=("portable", "opencv"), default="portable", help="vision backend")
    p.add_argument("--seed", type=int, default=0, help="seed of the whole study (default 0)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default 1; 0 = one per core)")
    p.add_argument("--out", default="evaluate-out", help="directory for results.json and the plots")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        from .. import _core  # noqa: F401
    except ImportError as exc:
        raise CliError(f"the compiled vision extension is not available ({exc}); install the package with pip") from None
    from ..sim.study import StudyConfig, calibrated, format_report, run_study, summarise, write_outputs

    jobs = args.jobs if args.jobs > 0 else (os.cpu_count() or 1)
    if args.jobs < 0:
        raise CliError(f"--jobs must be 0 (one per core) or positive, got {args.jobs}")
    cfg = StudyConfig(trials=args.trials, conditions=tuple(args.conditions), distances=tuple(args.distances),
                      objects=args.objects, ultrasound=args.ultrasound, seed=args.seed, n_frames=args.frames,
                      jobs=jobs, backend=args.backend,
                      only=tuple(t.strip() for t in args.only.split(",") if t.strip()), jpeg_quality=args.jpeg,
                      srf04_offset_m=args.srf04_offset, srf04_scale=args.srf04_scale,
                      srf04_target=args.srf04_calibration)
    if not cfg.object_list():
        raise CliError(f"--only {args.only!r} selects none of the {args.objects} objects")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise CliError(f"--out {out} exists and is not a directory")
    t0 = time.monotonic()
    cfg = calibrated(cfg)
    results = run_study(cfg, progress=not args.no_progress)
    elapsed = time.monotonic() - t0
    summary = summarise(results, cfg)
    print(format_report(summary, cfg))
    paths = write_outputs(results, summary, cfg, out, elapsed)
    print(f"\n{len(results)} trials in {elapsed:.0f} s; wrote " + ", ".join(str(p) for p in paths))
    return 0
