import numpy as np
import pytest

import cvs_embedded as cvs
from cvs_embedded import _core
from cvs_embedded.synth import SyntheticObject, render

CAM = cvs.Camera(width=640, height=480, fx=554.3, fy=554.3, cx=319.5, cy=239.5)


@pytest.fixture(scope="module")
def vision():
    return cvs.Vision(CAM)


@pytest.fixture(scope="module")
def frame():
    return render(SyntheticObject(0.025, 0.115, "rect", 0.0, color_bgr=(150, 60, 30)), 0.30, CAM, seed=3)


def test_measure_returns_sizes(vision, frame):
    m = vision.measure(frame, 0.30)
    assert m.found and m.reason is None
    assert m.short_m == pytest.approx(0.025, rel=0.03)
    assert m.long_m == pytest.approx(0.115, rel=0.03)
    assert m.seed_source == "laser"
    assert abs(m.angle_rad) < 0.02


def test_estimate_takes_the_median_and_selects_the_grasp(vision, frame):
    frames = [render(SyntheticObject(0.025, 0.115, "rect", a, color_bgr=(150, 60, 30)), 0.30, CAM, seed=i)
              for i, a in enumerate([0, 3, -3, 5, 0, 2, -2, 1, 0, 4])]
    d = vision.estimate(frames, [0.30] * 10)
    assert d.n_valid == 10 and d.n_frames == 10
    assert str(d.grasp) == "LM"
    assert d.short_m == pytest.approx(0.025, rel=0.03)
    # one (N, H, W, 3) array works the same
    d2 = vision.estimate(np.stack(frames), np.full(10, 0.30))
    assert d2.grasp == d.grasp and d2.short_m == pytest.approx(d.short_m)


def test_estimate_skips_frames_where_nothing_was_found(vision, frame):
    blank = np.full_like(frame, 200)
    d = vision.estimate([frame, blank, frame, blank, frame], [0.3] * 5)
    assert d.n_valid == 3 and d.n_frames == 5 and str(d.grasp) == "LM"
    assert sum(not m.found for m in d.measurements) == 2
    d = vision.estimate([blank] * 4 + [frame], [0.3] * 5)
    assert d.grasp is None and d.n_valid == 1  # fewer than min_valid_frames (3)


def test_strided_views_are_measured_without_copy_and_identically(vision, frame):
    ref = vision.measure(frame, 0.3)
    big = np.zeros((480, 1280, 3), np.uint8)
    big[:, ::2] = frame
    view = big[:, ::2]  # pixel stride 6 bytes
    assert not view.flags.c_contiguous
    m = vision.measure(view, 0.3)
    assert (m.short_px, m.long_px, m.area_px) == (ref.short_px, ref.long_px, ref.area_px)
    rgb = np.ascontiguousarray(frame[..., ::-1])
    m2 = vision.measure(rgb[..., ::-1], 0.3)  # negative channel stride
    assert (m2.short_px, m2.long_px) == (ref.short_px, ref.long_px)


def test_backends_agree(frame):
    a = cvs.Vision(CAM).measure(frame, 0.3)
    b = cvs.Vision(CAM, backend="opencv").measure(frame, 0.3)
    assert a.area_px == b.area_px
    assert a.short_px == pytest.approx(b.short_px, abs=1e-3)
    assert a.long_px == pytest.approx(b.long_px, abs=1e-3)


def test_target_mask(vision, frame):
    vision.measure(frame, 0.3)
    mask = vision.target_mask()
    assert mask.shape == (480, 640) and mask.dtype == np.uint8
    assert mask.sum() == vision.measure(frame, 0.3).area_px


# ---- bad input ---------------------------------------------------------------------------------

@pytest.mark.parametrize("bad,exc,msg", [
    (np.zeros((480, 640, 3), np.float32), TypeError, "dtype uint8"),
    (np.zeros((480, 640, 3), np.uint16), TypeError, "dtype uint8"),
    ([[1, 2, 3]], TypeError, "numpy.ndarray"),
    (np.zeros((480, 640), np.uint8), ValueError, "3 dimensions"),
    (np.zeros((480, 640, 4), np.uint8), ValueError, "3 channels"),
    (np.zeros((0, 0, 3), np.uint8), ValueError, "empty"),
    (np.zeros((720, 1280, 3), np.uint8), ValueError, "larger than the workspace"),
    (np.zeros((240, 320, 3), np.uint8), ValueError, "Camera.scaled"),
])
def test_bad_frames_are_rejected_with_a_message(vision, bad, exc, msg):
    with pytest.raises(exc, match=msg) as info:
        vision.measure(bad, 0.3)
    assert "frame_bgr" in str(info.value)


@pytest.mark.parametrize("d,exc,msg", [
    (float("nan"), ValueError, "NaN"),
    (-0.3, ValueError, "positive"),
    (0.0, ValueError, "positive"),
    (25.0, ValueError, "implausible"),
    (0.001, ValueError, "implausible"),
    ("0.3", TypeError, "number"),
    (None, TypeError, "number"),
])
def test_bad_distances_are_rejected(vision, frame, d, exc, msg):
    with pytest.raises(exc, match=msg) as info:
        vision.measure(frame, d)
    assert "distance_m" in str(info.value)


def test_estimate_rejects_mismatched_lengths_and_empty_input(vision, frame):
    with pytest.raises(ValueError, match="3 frames but distances_m has 2"):
        vision.estimate([frame] * 3, [0.3, 0.3])
    with pytest.raises(ValueError, match="empty"):
        vision.estimate([], [])
    with pytest.raises(ValueError, match=r"distances_m\[1\]"):
        vision.estimate([frame, frame], [0.3, float("nan")])
    with pytest.raises(ValueError, match=r"frames_bgr\[1\]"):
        vision.estimate([frame, frame[:100]], [0.3, 0.3])
    with pytest.raises(TypeError, match="frames_bgr"):
        vision.estimate((frame for _ in range(2)), [0.3, 0.3])


def test_core_engine_rejects_frames_larger_than_its_workspace(frame):
    eng = _core.Engine(CAM._core(), _core.VisionConfig(), "portable", 320, 240)
    with pytest.raises(ValueError, match="larger than the workspace of 320x240"):
        eng.measure(frame, 0.3)
    assert eng.workspace_bytes == _core.required_bytes(320, 240, _core.default_max_runs(320, 240))


def test_camera_and_vision_arguments_are_checked():
    with pytest.raises(ValueError, match="Camera.fx"):
        cvs.Camera(fx=-1.0)
    with pytest.raises(TypeError, match="Camera.width"):
        cvs.Camera(width=640.5)
    with pytest.raises(ValueError, match="Camera.cx"):
        cvs.Camera(cx=float("nan"))
    with pytest.raises(TypeError, match="camera"):
        cvs.Vision("camera")
    with pytest.raises(ValueError, match="backend"):
        cvs.Vision(CAM, backend="gpu")
    with pytest.raises(TypeError, match="aim"):
        cvs.Vision(CAM).measure(np.zeros((480, 640, 3), np.uint8), 0.3, aim=5)


def test_camera_scaled_keeps_the_field_of_view():
    c = CAM.scaled(320, 240)
    assert c.fx == pytest.approx(277.15) and c.cx == pytest.approx(159.5)
    f = render(SyntheticObject(0.03, 0.12, "rect", 0.0, color_bgr=(150, 60, 30)), 0.4, c, seed=1)
    m = cvs.Vision(c).measure(f, 0.4)
    assert m.long_m == pytest.approx(0.12, rel=0.03)


@pytest.mark.parametrize("backend", ["portable", "opencv"])
def test_ranger_parallax_sizes_the_target_at_its_depth(frame, backend):
    # the ranger 3 cm to the right of the lens and 8 cm above it: the target (near the image
    # centre) at depth 0.30 m is sqrt(0.30^2 + 0.03^2 + 0.08^2) from it, give or take the
    # centroid's small offset from the axis
    cfg = {"vision": {"ranger_parallax": True, "ranger_x_m": 0.03, "ranger_y_m": -0.08, "ranger_z_m": 0.0}}
    v = cvs.Vision(CAM, config=cfg, backend=backend)
    plain = cvs.Vision(CAM, backend=backend).measure(frame, 0.30)
    r = float(np.sqrt(0.30**2 + 0.03**2 + 0.08**2))
    m = v.measure(frame, r)
    assert m.found
    assert m.distance_m == pytest.approx(0.30, abs=0.004)
    assert m.distance_m < r
    assert m.short_px == pytest.approx(plain.short_px, abs=1e-4)  # the pixels do not change
    assert m.long_m == pytest.approx(plain.long_m * m.distance_m / 0.30, rel=1e-4)
    # off (the default), the distance given is the depth, whatever the ranger's mount
    assert cvs.Vision(CAM, backend=backend).measure(frame, r).distance_m == pytest.approx(r)


def test_ranger_offset_out_of_range_is_a_config_error():
    with pytest.raises(cvs.ConfigError, match="ranger_y_m"):
        cvs.Vision(CAM, config={"vision": {"ranger_y_m": 0.8}})
