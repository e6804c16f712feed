"""Size accuracy on synthetic images of known S and L (issue: median relative error <= 3 %)."""
import numpy as np
import pytest

import cvs_embedded as cvs
from cvs_embedded.synth import SyntheticObject, render

CAM = cvs.Camera()
SIZES = [(0.01, 0.015), (0.015, 0.03), (0.01, 0.115), (0.025, 0.16), (0.03, 0.055), (0.04, 0.16),
         (0.05, 0.05), (0.06, 0.12), (0.08, 0.09), (0.10, 0.18), (0.02, 0.06), (0.035, 0.13)]
COLOURS = [(150, 60, 30), (40, 140, 60), (60, 60, 60), (30, 180, 230), (120, 40, 120)]


def _errors(distance, shape, backend="portable"):
    vision = cvs.Vision(CAM, backend=backend)
    rel_s, rel_l = [], []
    rng = np.random.default_rng(int(distance * 100))
    for i, (s, l) in enumerate(SIZES):
        if l * CAM.fy / distance > 0.9 * CAM.height and shape != "rect":
            continue
        angle = float(rng.uniform(-30, 30)) if l > s * 1.2 else 0.0
        obj = SyntheticObject(s, l, "ellipse" if (shape == "ellipse" or s == l) else shape, angle,
                              COLOURS[i % len(COLOURS)])
        img = render(obj, distance, CAM, noise_sigma=2.5, seed=i, horizon=None if l * CAM.fy / distance > 300 else 0.7)
        m = vision.measure(img, distance)
        assert m.found, (s, l, distance, m.reason)
        rel_s.append(abs(m.short_m - s) / s)
        rel_l.append(abs(m.long_m - l) / l)
    return np.median(rel_s), np.median(rel_l), rel_s, rel_l


@pytest.mark.parametrize("distance", [0.30, 0.50])
@pytest.mark.parametrize("shape", ["rect", "cylinder", "ellipse"])
def test_median_relative_size_error_at_most_3_percent(distance, shape):
    ms, ml, _, _ = _errors(distance, shape)
    assert ms <= 0.03, f"median S error {ms:.3%}"
    assert ml <= 0.03, f"median L error {ml:.3%}"


def test_opencv_backend_is_as_accurate():
    ms, ml, _, _ = _errors(0.30, "rect", backend="opencv")
    assert ms <= 0.03 and ml <= 0.03
