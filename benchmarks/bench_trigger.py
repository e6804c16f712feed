"""Trigger-to-preshape latency: from the EMG sample that sets the trigger bit to the last byte of the
preshape command on the wire, in rolling and in paper mode, measured in the same run.

    PYTHONPATH=python python3 benchmarks/bench_trigger.py [--n 40] [--block 20] [--json out.json]

A virtual user (VirtualEmg) aims at a Table 2 object of the synthetic scene and contracts the extensor;
the Controller (C++ EMG decoder and state machine, vision core, Hand driver) sends the preshape to the
firmware simulator, running as its own process on a pseudo-terminal. In PRESHAPED, each further
extensor contraction re-aims and sends a new preshape, so one session yields many triggers.

Reported apart, per trigger:
  onset -> trigger   EMG time from the contraction's start to the sample whose code bit rose: the MAV
                     window filling up to the threshold, plus the debounce (a property of the detector,
                     not of the processing)
  sample age         that sample's age when its block reached the controller: (n - 1 - k) / fs for
                     sample k of a block of n (the DAQ delivers whole blocks)
  host               host time from the block reaching the controller to the last byte of the
                     preshape frame handed to the port (decode, state machine, decision, protocol,
                     pyserial write + flush)
  wait               EMG time spent collecting frames after the trigger (paper mode only)
  total              sample age + host + wait: the trigger-to-preshape latency
The paper reports about 4 s (ten frames of ~0.3 s processing each after the trigger).
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path


import numpy as np  # noqa: E402


def pct(values, q):
    return float(np.percentile(values, q)) if values else float("nan")


def run_mode(mode: str, n: int, block: int, hand, frame_period: float | None = None) -> dict:
    import cvs_embedded as cvs
    from cvs_embedded.config import load_config
    from cvs_embedded.control.params import EmgParams
    from cvs_embedded.controller import Controller
    from cvs_embedded.io.scene_sim import SceneCamera, SceneUltrasound, SyntheticScene, table2_objects
    from cvs_embedded.io.virtual_user import SubjectProfile, VirtualEmg

    over = {"emg": {"block_samples": block}, "control": {"mode": mode}}
    if frame_period is not None:
        over["control"]["paper_frame_period_s"] = frame_period
    cfg = load_config(over)
    cam = cvs.Camera().scaled(320, 240)
    prof = SubjectProfile(flexor_gain_v=0.8, extensor_gain_v=0.8, noise_v=0.005, crosstalk=0.05,
                          fatigue_per_s=0.0, effort=0.4, effort_sd=0.0)
    ep = EmgParams(flexor_on=0.08, flexor_off=0.05, extensor_on=0.08, extensor_off=0.05, block_samples=block)
    user = VirtualEmg(prof, seed=11)
    scene = SyntheticScene(cam, seed=12)
    holder = {}
    clock = lambda: holder["c"].perceive_t_s  # noqa: E731
    ctl = Controller(emg=user, vision=cvs.Vision(cam, cfg), hand=hand, camera=SceneCamera(scene, clock),
                     ultrasound=SceneUltrasound(scene, clock), config=cfg, emg_params=ep)
    holder["c"] = ctl
    obj = next(o for o in table2_objects() if o.name == "Spray can")
    scene.set_trial(obj, 0.30, 0.0, 0.2, sonar_miss_p=0.0)
    spacing = 1.5 if mode == "rolling" else 3.0 + 10 * cfg.control.paper_frame_period_s
    onsets = [1.5 + i * spacing for i in range(n)]
    for t in onsets:
        user.contract("extensor", t, 0.4)
    end = onsets[-1] + spacing
    while ctl.now_s < end:
        ctl.step()
    trig = [e["t_s"] for e in ctl.log.of("transition") if e["action"] == "START_ESTIMATE"]
    lats = ctl.latencies
    rows = []
    for lat in lats:
        onset = max(t for t in onsets if t <= lat.trigger_t_s)
        rows.append({"onset_to_trigger_s": lat.trigger_t_s - onset, "wait_s": lat.decided_t_s - lat.trigger_t_s,
                     "total_s": lat.wire_latency_s, "grasp": lat.grasp})
    ages = [lat.sample_age_s for lat in lats]
    hosts = [lat.host_s for lat in lats]
    return {"mode": mode, "frame_period_s": cfg.control.paper_frame_period_s if mode == "paper" else None,
            "block_samples": block, "triggers": len(trig), "preshapes": len(lats), "rows": rows,
            "onset_to_trigger_ms": [1e3 * r["onset_to_trigger_s"] for r in rows],
            "sample_age_ms": [1e3 * a for a in ages], "host_ms": [1e3 * h for h in hosts],
            "wait_ms": [1e3 * r["wait_s"] for r in rows], "total_ms": [1e3 * r["total_s"] for r in rows]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=40, help="triggers in rolling mode (paper mode: n / 4)")
    ap.add_argument("--block", type=int, default=20, help="EMG samples per block (default 20 = 10 ms)")
    ap.add_argument("--json", help="also write the results to this JSON file")
    args = ap.parse_args()

    from cvs_embedded.hand import Hand, Simulator

    results = []
    with Simulator() as sim, Hand(sim.url, watchdog_ms=0) as hand:
        results.append(run_mode("rolling", args.n, args.block, hand))
        results.append(run_mode("paper", max(3, args.n // 4), args.block, hand))
        results.append(run_mode("paper", max(3, args.n // 4), args.block, hand, frame_period=1 / 30))
    print(f"Trigger-to-preshape latency, EMG at 2 kHz in blocks of {args.block} samples, firmware simulator on a pty")
    print(f"{'mode':22} {'n':>3} {'onset->trig ms':>15} {'age ms':>7} {'host ms':>8} {'host p95':>9} "
          f"{'wait ms':>9} {'total ms':>9} {'total p95':>10} {'vs rolling':>10}")
    base = statistics.median(results[0]["total_ms"])
    for r in results:
        name = r["mode"] if r["mode"] == "rolling" else f"paper ({r['frame_period_s'] * 1e3:.0f} ms/frame)"
        med = statistics.median(r["total_ms"])
        print(f"{name:22} {r['preshapes']:>3} {statistics.median(r['onset_to_trigger_ms']):15.1f} "
              f"{statistics.median(r['sample_age_ms']):7.2f} {statistics.median(r['host_ms']):8.2f} "
              f"{pct(r['host_ms'], 95):9.2f} {statistics.median(r['wait_ms']):9.1f} {med:9.1f} "
              f"{pct(r['total_ms'], 95):10.1f} {med / base:10.1f}x")
    print("paper (Dosen et al. 2010): about 4000 ms from the trigger to the start of preshaping")
    print("onset->trig: MAV window (100 ms) filling to the threshold + 10 ms debounce; not part of 'total'")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
