#!/usr/bin/env python3
"""Per-frame latency of Vision.measure(): portable backend, opencv backend and an idiomatic
OpenCV-Python pipeline doing the same job, in the same run, single-threaded, pinned to one core.

    python benchmarks/bench_vision.py [--frames 200] [--json out.json]

Prints one table of medians (and p90) per resolution with ratios against the OpenCV-Python
baseline. Frames are synthetic scenes of Table 2 sized objects (cycled), so every backend sees
the same pixels.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

os.environ.setdefault("OPENCV_FOR_THREADS_NUM", "1")  # the C++ OpenCV backend, single-threaded

import cv2  # noqa: E402
import numpy as np  # noqa: E402

import cvs_embedded as cvs  # noqa: E402
from cvs_embedded.synth import SyntheticObject, render  # noqa: E402

cv2.setNumThreads(1)


def opencv_python_pipeline(frame: np.ndarray, distance_m: float, cam: cvs.Camera) -> tuple[float, float]:
    """What a user would write with OpenCV-Python for the same job (the baseline)."""
    gx = cv2.Sobel(frame, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(frame, cv2.CV_32F, 0, 1, ksize=3)
    mag2 = (gx * gx + gy * gy).sum(axis=2)
    thr = max(48.0, 3.0 * float(np.sqrt(np.median(mag2[1:-1:8, 2:-1:4]))))
    edges = (mag2 > thr * thr).astype(np.uint8)
    edges = cv2.morphologyEx(edges, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
    h, w = edges.shape
    n, labels = cv2.connectedComponents((edges == 0).astype(np.uint8), connectivity=4)
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    fg = ~np.isin(labels, border[border > 0]) | (edges > 0)
    fg = cv2.morphologyEx(fg.astype(np.uint8), cv2.MORPH_OPEN, np.ones((5, 5), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(fg, connectivity=8)
    b, g, r = cv2.split(frame)
    red = (r >= 150) & ((r.astype(np.int16) - np.maximum(g, b)) >= 70)
    ys, xs = np.nonzero(red)
    sx, sy = (int(xs.mean()), int(ys.mean())) if 0 < len(xs) < 900 else (w // 2, h // 2)
    lab = labels[sy, sx]
    if lab == 0:
        return 0.0, 0.0
    cnts, _ = cv2.findContours((labels == lab).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    (_, _), (a, c), _ = cv2.minAreaRect(max(cnts, key=cv2.contourArea))
    return min(a, c) * distance_m / cam.fx, max(a, c) * distance_m / cam.fx


def frames_for(cam: cvs.Camera, n: int = 8) -> list[np.ndarray]:
    objs = [(0.025, 0.115, 0), (0.08, 0.25, 90), (0.06, 0.06, 0), (0.03, 0.055, 80),
            (0.04, 0.16, 5), (0.01, 0.13, -10), (0.10, 0.18, 90), (0.015, 0.03, 20)]
    cols = [(150, 60, 30), (40, 140, 60), (60, 60, 60), (30, 120, 200)]
    out = []
    for i, (s, l, a) in enumerate(objs[:n]):
        shape = "ellipse" if s == l else ("cylinder" if a == 90 else "rect")
        out.append(render(SyntheticObject(s, l, shape, a, cols[i % 4]), 0.5, cam, seed=i, noise_sigma=2.0))
    return out


def time_it(fn, frames, n: int) -> list[float]:
    for f in frames[:3]:
        fn(f)  # warm-up
    t = []
    for i in range(n):
        f = frames[i % len(frames)]
        t0 = time.perf_counter()
        fn(f)
        t.append(time.perf_counter() - t0)
    return t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=200, help="frames timed per cell (median reported)")
    ap.add_argument("--json", help="write the figures to this file")
    args = ap.parse_args()
    if args.frames < 1:
        ap.error("--frames must be positive")
    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[-1]})
    except (AttributeError, OSError):
        pass
    results = []
    print(f"Vision.measure() per-frame latency, single thread, median of {args.frames} frames (p90 in brackets)")
    print(f"{'resolution':>10} | {'pipeline':<28} | {'median ms':>9} | {'p90 ms':>7} | {'vs OpenCV-Python':>16}")
    print("-" * 84)
    for (w, h) in [(320, 240), (640, 480)]:
        cam = cvs.Camera().scaled(w, h)
        frames = frames_for(cam)
        portable = cvs.Vision(cam, backend="portable")
        opencv = cvs.Vision(cam, backend="opencv")
        rows = {
            "OpenCV-Python (baseline)": time_it(lambda f: opencv_python_pipeline(f, 0.5, cam), frames, args.frames),
            "cvs opencv backend": time_it(lambda f: opencv.measure(f, 0.5), frames, args.frames),
            "cvs portable backend": time_it(lambda f: portable.measure(f, 0.5), frames, args.frames),
        }
        base = statistics.median(rows["OpenCV-Python (baseline)"])
        for name, t in rows.items():
            med = statistics.median(t)
            p90 = sorted(t)[int(0.9 * (len(t) - 1))]
            ratio = base / med
            print(f"{w}x{h:<6} | {name:<28} | {med * 1e3:9.3f} | {p90 * 1e3:7.3f} | {ratio:15.1f}x")
            results.append({"width": w, "height": h, "pipeline": name, "median_ms": med * 1e3,
                            "p90_ms": p90 * 1e3, "speedup_vs_opencv_python": ratio})
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
