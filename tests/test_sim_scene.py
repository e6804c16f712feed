"""The renderer: true perspective, anti-aliased silhouettes, the laser spot, determinism."""
from __future__ import annotations

import numpy as np
import pytest

from cvs_embedded.sim.geometry import Box, Frustum, Material, Sphere
from cvs_embedded.sim.scene import Intrinsics, Laser, Pose, Scene, render
from cvs_embedded.sim.sensor import SensorParams, capture

K = Intrinsics()


def _scene(prims, **kw) -> Scene:
    for p in prims:
        p.obj_id = 2
    return Scene(prims, laser=None, **kw)


def _width_px(coverage: np.ndarray, row: int) -> float:
    return float(coverage[row].sum())


def test_fronto_parallel_face_projects_with_the_pinhole_model():
    # a thin 6 cm x 4 cm plate, its centre on the camera's axis height, 0.40 m away
    plate = Box(Material(), np.eye(3), np.array([0.0, 0.08, 0.40 + 0.0005]), half=(0.03, 0.02, 0.0005))
    r = render(_scene([plate]), Pose.level(0.08), K, ss=3)
    width = _width_px(r.coverage, int(round(K.cy)))
    height = float(r.coverage[:, int(round(K.cx))].sum())
    assert width == pytest.approx(0.06 * K.fx / 0.40, abs=0.35)
    assert height == pytest.approx(0.04 * K.fy / 0.40, abs=0.35)
    # anti-aliased: the area equals the analytic one and the border pixels are fractional
    assert r.coverage.sum() == pytest.approx((0.06 * K.fx / 0.4) * (0.04 * K.fy / 0.4), rel=0.01)
    frac = (r.coverage > 0.05) & (r.coverage < 0.95)
    assert frac.sum() > 100
    assert r.target_min_depth_m == pytest.approx(0.40, abs=1e-4)


def test_standing_cylinder_silhouette_follows_the_tangent_lines():
    # the paper's effect: a 10 cm cylinder whose front is 0.30 m away looks narrower than 10 cm
    R, front = 0.05, 0.30
    cyl = Frustum(Material(), np.eye(3), np.array([0.0, 0.0, front + R]), r0=R, r1=R, h=0.18)
    r = render(_scene([cyl]), Pose.level(0.08), K, ss=3)
    dc = front + R
    expect_px = 2 * K.fx * R / np.sqrt(dc**2 - R**2)
    assert _width_px(r.coverage, int(round(K.cy))) == pytest.approx(expect_px, abs=0.5)
    apparent_m = expect_px * front / K.fx
    assert 0.084 < apparent_m < 0.090
    assert r.target_min_depth_m == pytest.approx(front, abs=2e-4)


def test_sphere_silhouette_is_a_circle_of_the_tangent_cone():
    R, front = 0.03, 0.30
    ball = Sphere(Material(), np.eye(3), np.array([0.0, 0.08, front + R]), radius=R)
    r = render(_scene([ball]), Pose.level(0.08), K, ss=3)
    alpha = np.arcsin(R / (front + R))
    # the cone's section by the image plane is a circle when the sphere is on the axis
    expect_area = np.pi * (K.fx * np.tan(alpha)) ** 2
    assert r.coverage.sum() == pytest.approx(expect_area, rel=0.01)


def test_table_and_wall_meet_where_perspective_puts_them():
    # with the camera level at height h, the table-wall line is h * fy / wall_z below the centre
    s = Scene([], laser=None, wall_z_m=0.85)
    r = render(s, Pose.level(0.08), K, ss=1)
    col = r.obj_id[:, 320]
    first_table_row = int(np.argmax(col == 0))
    assert first_table_row == pytest.approx(K.cy + 0.08 * K.fy / 0.85, abs=1.0)
    assert np.all(col[:first_table_row] == 1)


def test_laser_spot_is_a_saturated_red_disc_at_the_ground_truth_pixel():
    plate = Box(Material(bgr=(0.6, 0.6, 0.6)), np.eye(3), np.array([0.0, 0.08, 0.40 + 0.01]), half=(0.05, 0.05, 0.01))
    # laser 2.5 cm above the lens, aimed at the plate's centre
    d = np.array([0.0, 0.025, 0.40])
    s = _scene([plate])
    s.laser = Laser(origin_cam=(0.0, -0.025, 0.0), direction_cam=tuple(d / np.linalg.norm(d)))
    r = render(s, Pose.level(0.08), K, ss=3)
    assert r.laser_obj == 2
    u, v = r.laser_px
    assert u == pytest.approx(K.cx, abs=0.05) and v == pytest.approx(K.cy, abs=0.05)
    img = capture(r.radiance, np.random.default_rng(1), SensorParams(exposure_jitter=0.0)).image
    b, g, rr = (int(c) for c in img[int(round(v)), int(round(u))])
    assert rr == 255 and rr > g > b          # saturated red core (green crosstalk makes it pinkish)
    # a small red disc around it: a few pixels across, centred on the ground truth
    red = (img[..., 2].astype(int) - np.maximum(img[..., 1], img[..., 0]).astype(int)) > 70
    assert 4 <= red.sum() <= 400
    ys, xs = np.nonzero(red)
    assert np.hypot(xs.mean() - u, ys.mean() - v) < 1.0
    assert np.hypot(xs - u, ys - v).max() < 8
    # without the laser the same pixel is grey
    s.laser = None
    img2 = capture(render(s, Pose.level(0.08), K, ss=3).radiance, np.random.default_rng(1),
                   SensorParams(exposure_jitter=0.0)).image
    px = img2[int(round(v)), int(round(u))].astype(int)
    assert abs(px[2] - px[1]) < 30


def test_laser_hidden_behind_an_occluder_is_not_seen():
    target = Box(Material(), np.eye(3), np.array([0.0, 0.08, 0.50]), half=(0.05, 0.05, 0.01))
    # an occluder between the camera and the target, but not in the laser's path (the laser is
    # 10 cm to the right of the camera and parallel to the axis)
    occ = Box(Material(), np.eye(3), np.array([0.10, 0.08, 0.25]), half=(0.03, 0.06, 0.01))
    s = _scene([target, occ])
    s.laser = Laser(origin_cam=(0.10, 0.0, 0.0), direction_cam=(0.0, 0.0, 1.0))
    # the laser's own path is blocked by the occluder in front of it
    r = render(s, Pose.level(0.08), K, ss=1)
    assert r.laser_world[2] == pytest.approx(0.24, abs=1e-3)
    s.laser = Laser(origin_cam=(0.10, -0.10, 0.0), direction_cam=tuple(np.array([-0.10, 0.10, 0.50]) / np.linalg.norm([-0.10, 0.10, 0.50])))
    r2 = render(s, Pose.level(0.08), K, ss=1)
    assert r2.laser_obj == 2


def test_render_is_deterministic_for_a_seed():
    cyl = Frustum(Material(), np.eye(3), np.array([0.0, 0.0, 0.35]), r0=0.03, r1=0.03, h=0.12)
    s = _scene([cyl])
    a = render(s, Pose.level(0.08), K, ss=2, rng=np.random.default_rng(5)).radiance
    b = render(s, Pose.level(0.08), K, ss=2, rng=np.random.default_rng(5)).radiance
    assert np.array_equal(a, b)


def test_adaptive_supersampling_matches_full_supersampling():
    cyl = Frustum(Material(bands=((1, 0.04, 0.08, (0.1, 0.2, 0.7)),)), np.eye(3), np.array([0.01, 0.0, 0.35]),
                  r0=0.03, r1=0.03, h=0.12)
    s = _scene([cyl])
    small = Intrinsics(160, 120, 138.6, 138.6, 79.5, 59.5)
    a = render(s, Pose.level(0.08), small, ss=3, adaptive=True)
    b = render(s, Pose.level(0.08), small, ss=3, adaptive=False)
    assert abs(a.coverage.sum() - b.coverage.sum()) < 0.01 * b.coverage.sum()
    # radiance agrees away from the (stochastic) soft shadows
    diff = np.abs(a.radiance - b.radiance).max(axis=2)
    assert np.median(diff[a.obj_id == 2]) < 0.02


def test_bad_parameters_are_rejected():
    with pytest.raises(ValueError, match="ss"):
        render(Scene([]), Pose.level(0.08), K, ss=0)
    with pytest.raises(ValueError, match="width"):
        Intrinsics(width=2)
    with pytest.raises(ValueError, match="focal"):
        Intrinsics(fx=-1.0)
    with pytest.raises(ValueError, match="jpeg_quality"):
        SensorParams(jpeg_quality=300)


def test_sensor_noise_grows_in_dim_light():
    flat = np.full((120, 160, 3), 0.5, np.float32)
    bright = capture(flat, np.random.default_rng(0), SensorParams(exposure_jitter=0.0, bayer=False)).image
    dim_c = capture(flat * 0.02, np.random.default_rng(0), SensorParams(exposure_jitter=0.0, bayer=False))
    assert dim_c.gain > 1.0 and dim_c.exposure_s == pytest.approx(1 / 30)
    assert dim_c.image[..., 1].astype(float).std() > 1.5 * bright[..., 1].astype(float).std()
    assert dim_c.image.mean() < bright.mean()


def test_jpeg_compression_changes_the_frame_a_little():
    rng = np.random.default_rng(0)
    rad = rng.random((120, 160, 3)).astype(np.float32) * 0.5
    a = capture(rad, np.random.default_rng(1), SensorParams(exposure_jitter=0.0)).image
    b = capture(rad, np.random.default_rng(1), SensorParams(exposure_jitter=0.0, jpeg_quality=60)).image
    d = np.abs(a.astype(int) - b.astype(int))
    assert d.mean() > 0.5 and d.mean() < 30
