"""Generate the embedded test vectors: frames at the two embedded profiles and an EMG trace.

    PYTHONPATH=python python tests/data/embedded/generate.py      (needs the compiled extension)

Frames are rendered by :mod:`cvs_embedded.synth` (objects of the paper's Table 2 at known size and
distance, with blur, sensor noise and the laser spot) and written as binary PPM (P6, RGB order on
disk; the firmware's build step turns them into BGR). The EMG trace is two channels at the
configured sample rate: Gaussian noise shaped by burst envelopes, written as CSV in volts. The
manifest lists, per frame, the ultrasound readings the firmware feeds with it (jitter and one
drop-out) and the grasp the paper assigns to the object; per trace, the actions the state machine
must produce. The firmware, its host build and the Python tests all read these files.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import cvs_embedded as cvs
from cvs_embedded.synth import SyntheticObject, render

HERE = Path(__file__).resolve().parent
SAMPLE_RATE_HZ = 2000.0

# (id, object of Table 2, paper's grasp, SyntheticObject, distance [m])
FRAMES: dict[tuple[int, int], list[tuple[str, str, str, SyntheticObject, float]]] = {
    (160, 120): [
        ("big_bottle", "Big bottle", "PM", SyntheticObject(0.08, 0.25, "cylinder", 90, (60, 140, 40)), 0.70),
        ("spray_can", "Spray can", "PS", SyntheticObject(0.06, 0.12, "cylinder", 75, (40, 120, 40)), 0.45),
        ("rubber", "Rubber 2", "B", SyntheticObject(0.015, 0.03, "rect", 10, (120, 60, 160)), 0.15),
        ("bulb_box", "Light bulb box", "TM", SyntheticObject(0.05, 0.05, "rect", 0, (40, 200, 200)), 0.35),
    ],
    (320, 240): [
        ("pen", "Pen", "LS", SyntheticObject(0.012, 0.13, "rect", -15, (140, 50, 30)), 0.25),
        ("lego", "Lego element", "TS", SyntheticObject(0.03, 0.055, "rect", 15, (30, 30, 190)), 0.25),
        ("cylinder", "Cylinder", "PL", SyntheticObject(0.10, 0.18, "cylinder", 90, (80, 120, 180)), 0.60),
    ],
}
# Ultrasound readings per frame: offsets from the true distance [m]; None is a drop-out (the
# SRF04 returns nothing: the firmware passes 0, which the core rejects as InvalidDistance).
READING_OFFSETS_M = [0.0, 0.002, -0.003, 0.001, None, -0.001, 0.004, -0.002, 0.0, 0.003]

# EMG: (channel, start [s], end [s]) bursts of one control cycle, then the expected actions.
EMG_DURATION_S = 8.0
EMG_BURSTS = [
    ("flexor", 0.20, 0.45),    # flexor before any preshape: ignored (NoPreshape)
    ("extensor", 0.90, 1.20),  # IDLE -> ESTIMATING (StartEstimate) -> PRESHAPED (Preshape)
    ("flexor", 1.70, 2.00),    # PRESHAPED -> GRASPING (Close); after 1 s HOLDING
    ("extensor", 3.40, 3.70),  # HOLDING -> RELEASING (Open); after 3 s IDLE (Neutral)
    ("flexor", 7.20, 7.50),    # flexor in IDLE again: ignored
    ("extensor", 7.22, 7.50),  # ... together with the extensor: co-contraction
]
EXPECTED_ACTIONS = ["START_ESTIMATE", "PRESHAPE:{grasp}", "CLOSE:{grasp}", "OPEN", "NEUTRAL"]
NOISE_RMS_V = 0.010
BURST_RMS_V = 0.40


def write_ppm(path: Path, bgr: np.ndarray) -> None:
    h, w, _ = bgr.shape
    with open(path, "wb") as fh:
        fh.write(f"P6\n{w} {h}\n255\n".encode("ascii"))
        fh.write(np.ascontiguousarray(bgr[:, :, ::-1]).tobytes())


def emg_trace(seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    n = int(EMG_DURATION_S * SAMPLE_RATE_HZ)
    t = np.arange(n) / SAMPLE_RATE_HZ
    x = rng.normal(0.0, NOISE_RMS_V, (n, 2))
    for ch, t0, t1 in EMG_BURSTS:
        c = 0 if ch == "flexor" else 1
        # raised-cosine edges of 20 ms: muscles do not switch on in one sample
        ramp = np.clip(np.minimum(t - t0, t1 - t) / 0.02, 0.0, 1.0)
        env = 0.5 - 0.5 * np.cos(np.pi * ramp)
        x[:, c] += env * rng.normal(0.0, BURST_RMS_V, n)
    return x


def main() -> None:
    base = cvs.Camera()
    manifest: dict = {"format": 1, "sample_rate_hz": SAMPLE_RATE_HZ, "profiles": []}
    for (w, h), frames in FRAMES.items():
        cam = base.scaled(w, h)
        out_dir = HERE / f"{w}x{h}"
        out_dir.mkdir(exist_ok=True)
        entries = []
        for i, (fid, obj_name, grasp, obj, dist) in enumerate(frames):
            img = render(obj, dist, cam, seed=100 + i)
            write_ppm(out_dir / f"{fid}.ppm", img)
            readings = [0.0 if o is None else round(dist + o, 4) for o in READING_OFFSETS_M]
            entries.append({"id": fid, "file": f"{w}x{h}/{fid}.ppm", "object": obj_name,
                            "expected_grasp": grasp, "distance_m": dist, "distance_readings_m": readings,
                            "short_m": obj.short_m, "long_m": obj.long_m})
        manifest["profiles"].append({"name": f"{w}x{h}", "width": w, "height": h,
                                     "camera": {"fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy},
                                     "frames": entries})
    x = emg_trace()
    with open(HERE / "emg_trace.csv", "w") as fh:
        fh.write("flexor_v,extensor_v\n")
        for a, b in x:
            fh.write(f"{a:.5f},{b:.5f}\n")
    manifest["emg"] = {"file": "emg_trace.csv", "samples": len(x),
                       "bursts": [{"channel": c, "start_s": t0, "end_s": t1} for c, t0, t1 in EMG_BURSTS],
                       "expected_actions": EXPECTED_ACTIONS}
    (HERE / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")


if __name__ == "__main__":
    main()
