"""EMG onset detection on an independent generator: NeuroKit2's ``emg_simulate`` (2 kHz, bursts of
1 s, exact true onsets from its layout), scored for detection delay, misses and false triggers per
minute. Our detector is causal (it runs sample by sample, as on the hand); NeuroKit2's offline
``silva`` and ``biosppy`` detectors, which see the whole recording, are shown on the same signals
as a reference.

    PYTHONPATH=python python3 benchmarks/bench_onset.py [--minutes 2] [--no-reference] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path


import numpy as np  # noqa: E402

FS = 2000


def nk_signal(nk, seed: int, duration_s: int, bursts: int, noise: float):
    x = nk.emg_simulate(duration=duration_s, sampling_rate=FS, burst_number=bursts, burst_duration=1.0,
                        noise=noise, random_state=seed)
    n_quiet = int(1000 * (duration_s - bursts * 1.0) / (bursts + 1))
    onsets = [(k * (n_quiet + 1000) + n_quiet) / 1000.0 for k in range(bursts)]
    return np.asarray(x, dtype=np.float64), onsets


def score_edges(edges_s, onsets, minutes, max_delay=0.25, early=0.05):
    used = np.zeros(len(edges_s), bool)
    delays = []
    for t in onsets:
        cand = np.flatnonzero(~used & (edges_s >= t - early) & (edges_s <= t + max_delay))
        if cand.size:
            used[cand[0]] = True
            delays.append(edges_s[cand[0]] - t)
    return {"n": len(onsets), "detected": len(delays), "delays_ms": [1e3 * d for d in delays],
            "false_per_min": float((~used).sum()) / minutes}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--minutes", type=float, default=2.0, help="signal length per noise level")
    ap.add_argument("--no-reference", action="store_true", help="skip NeuroKit2's offline detectors (slow)")
    ap.add_argument("--json")
    args = ap.parse_args()
    import neurokit2 as nk

    from cvs_embedded.control.emg import EmgDecoder
    from cvs_embedded.control.onset import rising_edges
    from cvs_embedded.control.params import EmgParams

    duration = int(args.minutes * 60)
    bursts = max(2, duration // 5)
    rows = []
    print(f"NeuroKit2 emg_simulate, {duration} s per noise level, {bursts} bursts of 1 s, 2 kHz; "
          f"our decoder: 10 Hz DC blocker, MAV 100 ms, hysteresis, 10 ms debounce")
    print(f"{'noise':>6} {'detector':26} {'detected':>9} {'delay median ms':>16} {'max ms':>7} "
          f"{'false/min':>10} {'time s':>7}")
    for noise, (on, off) in ((0.01, (0.15, 0.10)), (0.1, (0.2, 0.14)), (0.3, (0.40, 0.32))):
        x, onsets = nk_signal(nk, 7, duration, bursts, noise)
        minutes = len(x) / FS / 60
        t0 = time.perf_counter()
        p = EmgParams(flexor_on=on, flexor_off=off, extensor_on=on, extensor_off=off)
        codes = EmgDecoder(p).process(np.column_stack([x, x]))
        el = time.perf_counter() - t0
        r = score_edges(rising_edges(codes, 0) / FS, onsets, minutes)
        rows.append({"noise": noise, "detector": f"cvs causal (on {on:g} V)", "time_s": el, **r})
        if not args.no_reference and noise == 0.01:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cleaned = nk.emg_clean(x, sampling_rate=FS)
                for m in ("silva", "biosppy"):
                    t0 = time.perf_counter()
                    _, info = nk.emg_activation(emg_cleaned=cleaned, sampling_rate=FS, method=m)
                    el = time.perf_counter() - t0
                    r = score_edges(np.asarray(info["EMG_Onsets"], dtype=float) / FS, onsets, minutes)
                    rows.append({"noise": noise, "detector": f"neurokit2 {m} (offline)", "time_s": el, **r})
        for row in rows:
            if row["noise"] != noise:
                continue
            d = row["delays_ms"]
            print(f"{noise:6.2f} {row['detector']:26} {row['detected']:>4}/{row['n']:<4} "
                  f"{np.median(d) if d else float('nan'):16.1f} {max(d) if d else float('nan'):7.1f} "
                  f"{row['false_per_min']:10.2f} {row['time_s']:7.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
