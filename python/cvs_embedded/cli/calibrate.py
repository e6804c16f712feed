"""``cvs-embedded calibrate``: per-subject EMG thresholds from rest and maximal contraction.

    cvs-embedded calibrate --daq Dev1 --out subject01.toml        # guided, on the bench
    cvs-embedded calibrate --simulate S03 --out s03.toml          # a virtual subject
    cvs-embedded run --config subject01.toml ...                  # use it

For each channel: ``on = rest_p99 + on_fraction * (mvc - rest_p99)`` and ``off`` likewise with
``off_fraction`` (rest_p99: 99th percentile of the rest MAV; mvc: median MAV over the strongest
second of the contraction). The levels go into the ``[emg]`` section of the output file; other
sections of an existing file are kept.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any, Mapping

from . import CliError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("calibrate", help="set a subject's EMG thresholds from rest and maximal contraction",
                       description="Record rest and a maximal contraction of the flexor and the extensor, "
                                   "derive each channel's on/off thresholds and write them to a config file.")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--daq", metavar="DEV", help="NI DAQ device (e.g. Dev1)")
    src.add_argument("--simulate", metavar="SUBJECT", help="a virtual subject, e.g. S03 (of the demo's 13)")
    p.add_argument("--emg-channels", default="ai0,ai1", help="flexor,extensor analogue inputs (default ai0,ai1)")
    p.add_argument("--terminal", default="DIFF", choices=("DIFF", "RSE", "NRSE", "PSEUDO_DIFF", "DEFAULT"),
                   help="analogue input terminal configuration (default DIFF)")
    p.add_argument("--out", required=True, help="TOML file to write (updated if it exists)")
    p.add_argument("--rest-s", type=float, default=5.0, help="rest recording length (default 5 s)")
    p.add_argument("--mvc-s", type=float, default=3.0, help="contraction recording length (default 3 s)")
    p.add_argument("--on-fraction", type=float, default=0.15)
    p.add_argument("--off-fraction", type=float, default=0.10)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--config", help="base configuration (default: the package defaults)")
    p.set_defaults(func=run)


# ------------------------------------------------------------------------------------------
# a small TOML writer for configuration files (tables of scalars and lists, nested tables)
# ------------------------------------------------------------------------------------------
def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write {v!r} to TOML")
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def dump_toml(data: Mapping[str, Any], header: str = "") -> str:
    lines = [f"# {h}" for h in header.splitlines()] if header else []

    def table(name: str, t: Mapping[str, Any]) -> None:
        scalars = {k: v for k, v in t.items() if not isinstance(v, Mapping)}
        subs = {k: v for k, v in t.items() if isinstance(v, Mapping)}
        if scalars or not subs:
            lines.append("")
            lines.append(f"[{name}]")
            lines.extend(f"{k} = {_value(v)}" for k, v in scalars.items())
        for k, v in subs.items():
            table(f"{name}.{k}", v)

    top = {k: v for k, v in data.items() if not isinstance(v, Mapping)}
    lines.extend(f"{k} = {_value(v)}" for k, v in top.items())
    for k, v in data.items():
        if isinstance(v, Mapping):
            table(k, v)
    return "\n".join(lines).lstrip("\n") + "\n"


def _record_daq(args, fs: float) -> dict:
    from ..io.daq import NidaqEmg
    from .run import _pair

    chans = _pair(args.emg_channels, "--emg-channels")
    out = {}
    with NidaqEmg(args.daq, chans, sample_rate_hz=fs, terminal=args.terminal) as emg:
        def grab(seconds: float):
            import numpy as np

            n = int(seconds * fs)
            blocks = []
            while n > 0:
                k = min(n, int(fs // 10))
                _, b = emg.read(k)
                blocks.append(b.copy())
                n -= k
            return np.vstack(blocks)

        input("Relax both muscles completely and press Enter ...")
        print(f"  recording rest for {args.rest_s:g} s")
        rest = grab(args.rest_s)
        for ch, name in ((0, "flexor"), (1, "extensor")):
            input(f"Contract the finger {name}s as hard as you can, then press Enter and hold ...")
            time.sleep(0.2)
            print(f"  recording {args.mvc_s:g} s")
            mvc = grab(args.mvc_s)
            out[name] = (rest[:, ch].copy(), mvc[:, ch].copy())
    return out


def run(args: argparse.Namespace) -> int:
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib

    from ..config import ConfigError, load_config
    from ..control.emg import calibrate_channel

    cfg = load_config(args.config)
    p = cfg.emg
    if not 0 < args.off_fraction <= args.on_fraction < 1:
        raise CliError(f"need 0 < --off-fraction <= --on-fraction < 1, got {args.off_fraction}, {args.on_fraction}")
    if args.simulate:
        from ..io.virtual_user import simulate_calibration, virtual_subjects

        subjects = {s.name: s for s in virtual_subjects(13)}
        prof = subjects.get(args.simulate.upper())
        if prof is None:
            raise CliError(f"--simulate: unknown subject {args.simulate!r}; expected one of S01 .. S13")
        recs = simulate_calibration(prof, seed=args.seed, sample_rate_hz=p.sample_rate_hz,
                                    rest_s=args.rest_s, mvc_s=args.mvc_s)
        source = f"virtual subject {prof.name}"
    else:
        recs = _record_daq(args, p.sample_rate_hz)
        source = f"DAQ {args.daq} ({args.emg_channels})"
    levels = {}
    for name in ("flexor", "extensor"):
        rest, mvc = recs[name]
        try:
            c = calibrate_channel(rest, mvc, p, on_fraction=args.on_fraction, off_fraction=args.off_fraction)
        except ValueError as exc:
            raise CliError(f"{name}: {exc}") from None
        levels[name] = c
        print(f"{name:<9} rest MAV {c.rest_mav:.4f} V (p99 {c.rest_p99:.4f})  max MAV {c.mvc_mav:.4f} V  "
              f"SNR {c.snr:5.1f}  ->  on {c.on:.4f} V, off {c.off:.4f} V")
    out = Path(args.out)
    data: dict = {}
    if out.exists():
        try:
            data = tomllib.loads(out.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise CliError(f"{out} exists but is not valid TOML ({exc}); choose another --out") from None
    emg = dict(data.get("emg", {}))
    emg.update({"flexor_on": round(levels["flexor"].on, 6), "flexor_off": round(levels["flexor"].off, 6),
                "extensor_on": round(levels["extensor"].on, 6), "extensor_off": round(levels["extensor"].off, 6)})
    data["emg"] = emg
    text = dump_toml(data, header=f"cvs-embedded configuration\nEMG thresholds calibrated "
                                  f"{time.strftime('%Y-%m-%d %H:%M', time.localtime())} from {source}")
    try:
        load_config(tomllib.loads(text))  # the file must load before it is written
    except ConfigError as exc:
        raise CliError(f"the calibrated values do not validate: {exc}") from None
    out.write_text(text)
    print(f"wrote {out}")
    sys.stdout.flush()
    return 0
