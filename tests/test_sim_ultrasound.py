"""The SRF04 model: first echo above threshold, beam cone, misses, timing and limits."""
from __future__ import annotations

import numpy as np
import pytest

from cvs_embedded.sim.geometry import Frustum, Material
from cvs_embedded.sim.objects import build_object, get_object
from cvs_embedded.sim.scene import Pose, Scene
from cvs_embedded.sim.ultrasound import SRF04, speed_of_sound

POSE = Pose.level(0.08)


def _scene(*objs):
    prims = []
    for i, (name, x, z) in enumerate(objs):
        prims += build_object(get_object(name), 2 + i, x, z, 0.0)
    return Scene(prims, laser=None)


def _readings(sensor, scene, n=20, seed=0):
    rng = np.random.default_rng(seed)
    return [sensor.measure(scene, POSE, rng) for _ in range(n)]


def test_large_target_reads_its_front_surface():
    us = SRF04()
    for D in (0.30, 0.50):
        echoes = _readings(us, _scene(("Cylinder 10x18", 0.0, D)), n=10)
        for e in echoes:
            assert e.obj_id == 2
            # slant range from the sensor (3 cm beside the lens) to the front, plus detection delay
            assert D < e.distance_m < D + 0.03


def test_small_target_is_sometimes_missed_and_the_wall_wins():
    us = SRF04()
    echoes = _readings(us, _scene(("Rubber 1", 0.0, 0.50)), n=30)
    hit = [e for e in echoes if e.obj_id == 2]
    miss = [e for e in echoes if e.obj_id != 2]
    assert 0 < len(hit) < len(echoes)
    assert all(e.distance_m is not None and e.distance_m > 0.8 for e in miss)
    # a narrow, more sensitive beam finds it every time
    focused = SRF04(beam_width_deg=20.0, gain=SRF04().gain * 6)
    assert all(e.obj_id == 2 for e in _readings(focused, _scene(("Rubber 1", 0.0, 0.50)), n=10))


def test_nearer_object_in_the_cone_wins_over_the_target():
    us = SRF04()
    scene = _scene(("Rubber 2", 0.0, 0.50), ("Big bottle", -0.10, 0.25))
    echoes = _readings(us, scene, n=10)
    assert all(e.obj_id == 3 for e in echoes)
    assert all(0.25 < e.distance_m < 0.32 for e in echoes)


def test_empty_workspace_reads_the_wall_or_its_corner():
    e = _readings(SRF04(), Scene([], laser=None, wall_z_m=0.85), n=5)
    assert all(x.obj_id in (0, 1) and 0.85 <= x.distance_m <= 0.92 for x in e)


def test_timeout_when_nothing_returns_enough():
    e = SRF04(threshold=1e6).measure(_scene(("Cylinder 10x18", 0.0, 0.3)), POSE, np.random.default_rng(0))
    assert e.distance_m is None and e.pulse_us == 36_000.0


def test_out_of_range_readings_are_no_target():
    # a wall 4 m away: beyond the 3 m range
    # a wall 4 m away, the table far below the beam: the only echo is beyond the 3 m range
    e = SRF04(gain=1e6).measure(Scene([], laser=None, wall_z_m=4.0), Pose.level(6.0), np.random.default_rng(0))
    assert e.distance_m is None


def test_timing_is_quantised_to_the_carrier_cycle_without_jitter():
    us = SRF04(timing_noise_us=0.0)
    scene = _scene(("Cylinder 10x18", 0.0, 0.4))
    pulses = {round(x.pulse_us, 6) for x in _readings(us, scene, n=8)}
    for p in pulses:
        assert (p / 25.0) == pytest.approx(round(p / 25.0), abs=1e-6)


def test_warm_air_reads_shorter():
    scene = _scene(("Cylinder 10x18", 0.0, 0.5))
    cold = np.mean([e.distance_m for e in _readings(SRF04(temp_c=0.0, timing_noise_us=0), scene, n=5)])
    hot = np.mean([e.distance_m for e in _readings(SRF04(temp_c=40.0, timing_noise_us=0), scene, n=5)])
    ratio = speed_of_sound(0.0) / speed_of_sound(40.0)
    assert hot < cold
    assert hot / cold == pytest.approx(ratio, abs=0.02)


def test_bad_parameters():
    with pytest.raises(ValueError, match="beam_width_deg"):
        SRF04(beam_width_deg=0.0)
    with pytest.raises(ValueError, match="threshold"):
        SRF04(threshold=-1.0)


def test_dihedral_corner_of_object_and_table_strengthens_the_echo():
    # a short cylinder standing on the table returns more than its own face (the corner echo)
    cyl = Frustum(Material(), np.eye(3), np.array([0.0, 0.0, 0.53]), obj_id=2, r0=0.03, r1=0.03, h=0.05)
    us = SRF04()
    r, e, o = us.echoes(Scene([cyl], laser=None), POSE, np.random.default_rng(0))
    direct = e[(o == 2) & (r < 0.515)].sum()
    total = e[o == 2].sum()
    assert total > 1.3 * direct
