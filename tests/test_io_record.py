"""Record a session to disk and replay it: the same samples, frames, distances and events."""
from __future__ import annotations

import json

import numpy as np
import pytest

from cvs_embedded.io.record import Recorder, ReplayDistance, ReplayEmg, ReplayFrames, Session
from cvs_embedded.io.virtual_user import VirtualEmg, virtual_subjects


def test_round_trip(tmp_path):
    user = VirtualEmg(virtual_subjects(1)[0], seed=4)
    user.contract("extensor", 0.3)
    rng = np.random.default_rng(0)
    blocks = []
    with Recorder(tmp_path / "s", config={"emg": {"window_samples": 200}}, notes="bench") as rec:
        for i in range(50):
            t, b = user.read(20)
            blocks.append(b.astype(np.float32))
            rec.emg(t, b)
            if i % 10 == 0:
                img = rng.integers(0, 256, (24, 32, 3), dtype=np.uint8)
                rec.frame(t, img)
                rec.distance(t, 0.25 + i / 1000, 0.25 * 5800e-6)
        rec.distance(0.49, None)
        rec.event(0.3, "transition", source="IDLE", target="ESTIMATING")
    s = Session(tmp_path / "s")
    assert s.meta["emg"]["n_samples"] == 1000 and s.meta["frames"]["count"] == 5
    assert s.meta["config"]["emg"]["window_samples"] == 200 and s.meta["notes"] == "bench"
    emg = ReplayEmg(s)
    t0, a = emg.read(500)
    t1, b = emg.read(500)
    assert (t0, t1) == (0.0, pytest.approx(0.25))
    np.testing.assert_array_equal(np.vstack([a, b]), np.vstack(blocks))
    with pytest.raises(EOFError):
        emg.read(1)
    frames = ReplayFrames(s)
    f0 = frames.read()
    assert f0 is not None and f0.image.shape == (24, 32, 3)
    assert frames.at(0.11).t_s == pytest.approx(0.1)
    assert frames.at(-1.0) is None
    d = ReplayDistance(s)
    assert d.at(0.2).distance_m == pytest.approx(0.27)
    assert d.at(0.5).distance_m is None
    assert s.events() == [{"t_s": 0.3, "kind": "transition", "source": "IDLE", "target": "ESTIMATING"}]
    # frames are lossless
    rng = np.random.default_rng(0)
    np.testing.assert_array_equal(f0.image, rng.integers(0, 256, (24, 32, 3), dtype=np.uint8))


def test_gaps_are_recorded_and_bad_sessions_rejected(tmp_path):
    with Recorder(tmp_path / "g") as rec:
        rec.emg(0.0, np.zeros((20, 2)))
        rec.emg(0.5, np.zeros((20, 2)))  # expected 0.01
        with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
            rec.emg(0.51, np.zeros((20, 3)))
    ev = Session(tmp_path / "g").events()
    assert ev[0]["kind"] == "emg_gap" and ev[0]["expected_t_s"] == pytest.approx(0.01)
    with pytest.raises(FileExistsError):
        Recorder(tmp_path / "g")
    with pytest.raises(FileNotFoundError, match="session.json"):
        Session(tmp_path)
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "session.json").write_text(json.dumps({"format": "other"}))
    with pytest.raises(ValueError, match="format"):
        Session(tmp_path / "bad")
