"""Trials: ten frames with tremor, the conditions, readings and ground truth, determinism."""
from __future__ import annotations

import numpy as np
import pytest

from cvs_embedded.sim import SRF04, get_object, simulate_trial
from cvs_embedded.sim.scene import Intrinsics
from cvs_embedded.sim.trials import build_scene

SMALL = Intrinsics(320, 240, 277.15, 277.15, 159.5, 119.5)


def test_a_trial_has_frames_readings_and_ground_truth():
    tr = simulate_trial(get_object("Cylinder 10x18"), 0.30, "plain", seed=4, n_frames=3)
    assert len(tr.frames) == 3
    for f in tr.frames:
        assert f.image.shape == (480, 640, 3) and f.image.dtype == np.uint8
        t = f.truth
        assert (t.short_m, t.long_m) == (0.10, 0.18)
        assert 0.29 < t.distance_m < 0.315
        # the paper's underestimate of round objects: the image silhouette is ~8.7 cm wide
        assert 0.083 < t.silhouette_short_m < 0.091
        assert t.laser_on_target and t.laser_px is not None
        assert f.distance_m is not None and abs(f.distance_m - t.distance_m) < 0.04
    # tremor: the frames differ, the laser spot wanders by a little
    assert not np.array_equal(tr.frames[0].image, tr.frames[1].image)
    spots = np.array([f.truth.laser_px for f in tr.frames])
    assert 0 < np.ptp(spots, axis=0).max() < 25


def test_trials_are_deterministic_from_the_seed():
    a = simulate_trial(get_object("Pen"), 0.5, "textured", seed=11, n_frames=2, intrinsics=SMALL)
    b = simulate_trial(get_object("Pen"), 0.5, "textured", seed=11, n_frames=2, intrinsics=SMALL)
    c = simulate_trial(get_object("Pen"), 0.5, "textured", seed=12, n_frames=2, intrinsics=SMALL)
    assert all(np.array_equal(x.image, y.image) for x, y in zip(a.frames, b.frames))
    assert a.distances() == b.distances()
    assert not np.array_equal(a.frames[0].image, c.frames[0].image)


def test_ideal_ultrasound_gives_the_true_distance():
    tr = simulate_trial(get_object("Tennis ball"), 0.5, "plain", seed=2, n_frames=2, intrinsics=SMALL,
                        ultrasound=None)
    for f in tr.frames:
        assert f.distance_m == pytest.approx(f.truth.distance_m)
        assert 0.49 < f.distance_m < 0.515


def test_conditions_change_the_scene_as_named():
    spec = get_object("Spray can")
    base = simulate_trial(spec, 0.3, "plain", seed=5, n_frames=1, intrinsics=SMALL).frames[0].image.astype(float)
    dim = simulate_trial(spec, 0.3, "dim", seed=5, n_frames=1, intrinsics=SMALL).frames[0].image.astype(float)
    tex = simulate_trial(spec, 0.3, "textured", seed=5, n_frames=1, intrinsics=SMALL).frames[0].image.astype(float)
    # dim: darker and noisier (flat wall patch at the top of the frame)
    assert dim.mean() < base.mean()
    assert dim[5:40, 5:60, 1].std() > 1.5 * base[5:40, 5:60, 1].std()

    # textured: far more gradient energy in the background
    def grad(im):
        g = im[..., 1]
        return np.abs(np.diff(g, axis=1)).mean()

    assert grad(tex) > 2 * grad(base)
    scene, _ = build_scene(spec, 0.3, "clutter", np.random.default_rng(3))
    assert len({p.obj_id for p in scene.prims}) >= 3   # the target and at least two others


def test_bad_trial_arguments():
    with pytest.raises(ValueError, match="condition"):
        simulate_trial(get_object("Pen"), 0.3, "foggy")
    with pytest.raises(ValueError, match="distance_m"):
        simulate_trial(get_object("Pen"), 0.9, "plain")
    with pytest.raises(ValueError, match="n_frames"):
        simulate_trial(get_object("Pen"), 0.3, "plain", n_frames=0)


def test_small_target_readings_include_misses():
    # Rubber 1 at 0.5 m: the SRF04 misses it in some frames (the wall corner answers instead)
    tr = simulate_trial(get_object("Rubber 1"), 0.5, "plain", seed=1, n_frames=12, intrinsics=SMALL,
                        ultrasound=SRF04())
    srcs = [f.truth.sonar_obj for f in tr.frames]
    assert 2 in srcs and any(s != 2 for s in srcs)
