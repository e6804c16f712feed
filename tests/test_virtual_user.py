"""Virtual users: bursts where scheduled, crosstalk, fatigue, per-subject variety, determinism."""
from __future__ import annotations

import numpy as np
import pytest

from cvs_embedded.io.virtual_user import SubjectProfile, VirtualEmg, simulate_calibration, virtual_subjects

FS = 2000


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x - x.mean()))))


def test_burst_amplitude_crosstalk_and_rest():
    p = SubjectProfile(flexor_gain_v=1.0, extensor_gain_v=0.5, noise_v=0.01, crosstalk=0.2, hum_v=0.0,
                       dc_offset_v=0.1, fatigue_per_s=0.0)
    u = VirtualEmg(p, seed=1)
    u.contract("flexor", 1.0, 2.0, effort=0.5)
    t0, x = u.read(4 * FS)
    assert t0 == 0.0 and x.shape == (4 * FS, 2)
    rest, act = x[: FS // 2], x[int(1.2 * FS): int(2.8 * FS)]
    assert rest.mean(axis=0) == pytest.approx([0.1, 0.1], abs=0.005)   # the amplifier offset
    assert _rms(rest[:, 0]) == pytest.approx(0.01, rel=0.15)
    assert _rms(act[:, 0]) == pytest.approx(0.5, rel=0.1)              # effort x gain
    assert _rms(act[:, 1]) == pytest.approx(0.2 * 0.5, rel=0.15)       # crosstalk
    assert u.t_s == pytest.approx(4.0)


def test_fatigue_lowers_amplitude_and_recovers():
    p = SubjectProfile(fatigue_per_s=0.2, recovery_s=50.0, noise_v=0.0, hum_v=0.0, dc_offset_v=0.0)
    u = VirtualEmg(p, seed=2)
    u.contract("extensor", 0.0, 10.0, effort=1.0)
    _, x = u.read(10 * FS)
    first, last = _rms(x[FS // 10: FS, 1]), _rms(x[9 * FS:, 1])
    assert last < 0.35 * first
    assert u.fatigue[1] < 0.3 and u.fatigue[0] == pytest.approx(1.0)
    for _ in range(30):
        u.read(10 * FS)   # 300 s of rest
    assert u.fatigue[1] > 0.9


def test_subjects_differ_and_are_deterministic():
    a = virtual_subjects(13, seed=1)
    b = virtual_subjects(13, seed=1)
    assert a == b and len({s.flexor_gain_v for s in a}) == 13
    assert [s.name for s in a[:2]] == ["S01", "S02"]
    x1 = VirtualEmg(a[0], seed=5).read(100)[1]
    x2 = VirtualEmg(a[0], seed=5).read(100)[1]
    np.testing.assert_array_equal(x1, x2)
    with pytest.raises(ValueError):
        virtual_subjects(0)
    with pytest.raises(KeyError):
        VirtualEmg(a[0]).contract("biceps")
    with pytest.raises(ValueError, match="effort"):
        VirtualEmg(a[0]).contract("flexor", effort=3.0)


def test_calibration_recordings():
    cal = simulate_calibration(SubjectProfile(), seed=0)
    rest, mvc = cal["flexor"]
    assert rest.shape == (5 * FS,) and mvc.shape == (3 * FS,)
    assert _rms(mvc) > 20 * _rms(rest)
