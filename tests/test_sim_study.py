"""The accuracy study: the paper's scores, the summary, the outputs and the CLI."""
from __future__ import annotations

import json

import numpy as np
import pytest

from cvs_embedded.sim.study import (StudyConfig, TrialResult, format_report, is_functional, summarise,
                                    trial_seed, write_outputs)


@pytest.mark.parametrize("truth,pred,ok", [
    ("PM", "PM", True), ("PM", "PL", True), ("PM", "PS", False), ("PS", "PL", True),
    ("LS", "LM", True), ("LL", "LM", False), ("TS", "TM", True), ("TM", "TS", False),
    ("B", "TS", True), ("B", "TM", False), ("TS", "B", False), ("PL", "LL", False), ("LS", None, False),
])
def test_functionally_right_follows_the_paper(truth, pred, ok):
    assert is_functional(truth, pred) is ok


def _result(truth, pred, cond="plain", d=0.3, s=0.05, l_=0.1, obj="X") -> TrialResult:
    return TrialResult(object=obj, truth=truth, condition=cond, distance_m=d, trial=0, seed=1, pred=pred,
                       short_m=s, long_m=l_, n_valid=10, n_measured=10, nominal_short_m=0.05, nominal_long_m=0.10,
                       silhouette_short_m=0.045, silhouette_long_m=0.10, true_distance_m=d, reading_m=d,
                       sonar_on_target=1.0, laser_on_target=1.0, reasons={"found": 10})


def test_summary_counts_the_three_accuracies_and_the_confusion():
    cfg = StudyConfig(trials=1, conditions=("plain", "dim"))
    rs = [_result("PM", "PM"), _result("PM", "PL"), _result("LM", "LL", "dim", 0.5), _result("B", "TS", "dim", 0.5),
          _result("TM", None, "plain", 0.5)]
    s = summarise(rs, cfg)
    g = s["groups"]["all"]
    assert g["n"] == 5
    assert g["nine"] == pytest.approx(20.0)
    assert g["functional"] == pytest.approx(80.0)
    assert g["type"] == pytest.approx(60.0)   # PM/PL, LM/LL, PM/PM
    assert s["groups"]["condition dim"]["nine"] == pytest.approx(0.0)
    conf = np.array(s["confusion"]["counts"])
    labels = s["confusion"]["labels_pred"]
    assert conf.sum() == 5
    assert conf[s["confusion"]["labels_true"].index("TM"), labels.index("none")] == 1
    assert s["fig8"] == {"right grasp": 1, "right type, larger size": 2, "similar grasp (TS for B)": 1,
                         "no decision": 1}
    err = s["size_errors"]["plain @ 0.30 m"]["short_vs_nominal"]
    assert err["n"] == 2 and err["median"] == pytest.approx(0.0)
    text = format_report(s, cfg)
    assert "paper (Dosen 2010)" in text and "nine grasps" in text and "confusion matrix" in text


def test_outputs_are_written(tmp_path):
    cfg = StudyConfig(trials=1)
    rs = [_result("PM", "PM"), _result("LS", "TS", d=0.5)]
    paths = write_outputs(rs, summarise(rs, cfg), cfg, tmp_path)
    names = {p.name for p in paths}
    assert names == {"results.json", "confusion.png", "fig8.png", "size_errors.png"}
    doc = json.loads((tmp_path / "results.json").read_text())
    assert len(doc["trials"]) == 2 and doc["trials"][1]["correct"] is False
    for p in paths:
        assert p.stat().st_size > 1000


def test_study_config_rejects_bad_values():
    with pytest.raises(ValueError, match="trials"):
        StudyConfig(trials=0)
    with pytest.raises(ValueError, match="condition 'foggy'"):
        StudyConfig(conditions=("foggy",))
    with pytest.raises(ValueError, match="distance"):
        StudyConfig(distances=(2.0,))
    with pytest.raises(ValueError, match="ultrasound"):
        StudyConfig(ultrasound="lidar")
    with pytest.raises(ValueError, match="unknown object"):
        StudyConfig(only=("teapot",))
    with pytest.raises(ValueError, match="jpeg_quality"):
        StudyConfig(jpeg_quality=101)


def test_trial_seeds_differ_per_trial_and_repeat_per_study_seed():
    a = {trial_seed(0, o, d, c, k) for o in range(3) for d in range(2) for c in ("plain", "dim") for k in range(3)}
    assert len(a) == 36
    assert trial_seed(7, 1, 1, "plain", 2) == trial_seed(7, 1, 1, "plain", 2)
    assert trial_seed(7, 1, 1, "plain", 2) != trial_seed(8, 1, 1, "plain", 2)


def test_end_to_end_small_study_through_the_vision_api(tmp_path):
    pytest.importorskip("cvs_embedded._core")
    from cvs_embedded.sim.study import run_study

    cfg = StudyConfig(trials=1, distances=(0.30,), only=("Pen box 2", "Plastic box"), n_frames=4, ss=2,
                      srf04_offset_m=0.0)
    rs = run_study(cfg, progress=False)
    assert [r.object for r in rs] == ["Pen box 2", "Plastic box"]
    for r in rs:
        assert r.n_measured == 4 and r.truth == "LL"
        assert 0.28 < r.true_distance_m < 0.32
        assert r.reading_m is not None and abs(r.reading_m - r.true_distance_m) < 0.05
    # reproducible from the study seed
    again = run_study(cfg, progress=False)
    assert [(r.pred, r.short_m, r.long_m) for r in again] == [(r.pred, r.short_m, r.long_m) for r in rs]


def test_cli_rejects_bad_arguments(capsys):
    from cvs_embedded.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["evaluate", "--conditions", "foggy"])
    assert exc.value.code == 2
    assert "unknown condition 'foggy'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["evaluate", "--distances", "3.0"])
    assert "outside the workspace" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["evaluate", "--trials", "0"])
    assert "positive integer" in capsys.readouterr().err


def test_cli_runs_a_tiny_study(tmp_path, capsys):
    pytest.importorskip("cvs_embedded._core")
    from cvs_embedded.cli import main

    code = main(["evaluate", "--trials", "1", "--distances", "0.3", "--only", "pen-box-2", "--frames", "3",
                 "--jpeg", "80", "--srf04-offset", "0.015", "--out", str(tmp_path / "ev"), "--no-progress"])
    assert code == 0
    out = capsys.readouterr().out
    assert "paper (Dosen 2010)" in out and "Pen box 2" in out and "JPEG quality 80" in out
    assert "SRF04 readings corrected to (reading -1.50 cm) / 1.0000" in out
    assert (tmp_path / "ev" / "results.json").exists()
    code = main(["evaluate", "--only", "rubber-1", "--objects", "extra", "--out", str(tmp_path / "x")])
    assert code == 2


def test_failure_causes_are_attributed_in_order():
    pytest.importorskip("cvs_embedded._core")
    from dataclasses import replace

    from cvs_embedded.sim.study import failure_cause

    base = replace(_result("PM", "PL"), silhouette_short_m=0.08, silhouette_long_m=0.25,
                   seed_sources={"laser": 10})
    assert failure_cause(replace(base, pred="PM")) is None
    assert failure_cause(replace(base, pred=None)) == "no decision"
    assert failure_cause(replace(base, reading_m=0.36, true_distance_m=0.30)) == "distance misread"
    # a 10 cm cylinder whose silhouette is 8.7 cm: even perfect segmentation says PM, not PL
    assert failure_cause(replace(base, truth="PL", pred="PM", silhouette_short_m=0.087)) == "perspective (silhouette)"
    assert failure_cause(replace(base, seed_sources={"centre": 8, "laser": 2})) == "laser spot not used"
    assert failure_cause(base) == "segmentation"


def test_srf04_calibration_removes_the_walk_error_of_a_graspable_object():
    from cvs_embedded.sim.objects import get_object
    from cvs_embedded.sim.study import calibrate_srf04, calibrated
    from cvs_embedded.sim.trials import simulate_trial
    from cvs_embedded.sim.ultrasound import SRF04

    off, scale = calibrate_srf04(seed=0, trials=1)
    # the echo's rise to the threshold makes the raw reading long, the more so the further
    assert -0.01 < off < 0.02 and 1.0 < scale < 1.08
    assert (off, scale) == calibrate_srf04(seed=0, trials=1)
    # an object that is not the calibration target: the corrected readings are nearer the truth
    trial = simulate_trial(get_object("Small bottle"), 0.45, "plain", seed=99, n_frames=10, ultrasound=SRF04(), ss=1)
    pairs = [(f.distance_m, f.truth.distance_m) for f in trial.frames if f.distance_m is not None]
    assert len(pairs) >= 8
    raw = np.median([r / t - 1 for r, t in pairs])
    fixed = np.median([(r - off) / scale / t - 1 for r, t in pairs])
    assert raw > 0.02 and abs(fixed) < 0.5 * raw and abs(fixed) < 0.02
    p_off, p_scale = calibrate_srf04(seed=0, target="plate", trials=1)
    assert -0.01 < p_off < 0.04 and 0.98 < p_scale < 1.08 and (p_off, p_scale) != (off, scale)
    with pytest.raises(ValueError, match="calibration target 'wall'"):
        calibrate_srf04(target="wall")
    with pytest.raises(ValueError, match="two different distances"):
        calibrate_srf04(distances=(0.3, 0.3))
    # the study calibrates only when it uses the SRF04 and is given no offset
    assert calibrated(StudyConfig(srf04_offset_m=0.01)).srf04_scale == 1.0
    assert calibrated(StudyConfig(srf04_offset_m=0.01, srf04_scale=1.02)).srf04_scale == 1.02
    assert calibrated(StudyConfig(ultrasound="ideal")).srf04_offset_m is None
    with pytest.raises(ValueError, match="srf04_offset_m"):
        StudyConfig(srf04_offset_m=0.5)
    with pytest.raises(ValueError, match="srf04_scale needs srf04_offset_m"):
        StudyConfig(srf04_scale=1.02)
    with pytest.raises(ValueError, match="srf04_scale must be"):
        StudyConfig(srf04_offset_m=0.0, srf04_scale=2.0)
    with pytest.raises(ValueError, match="srf04_target"):
        StudyConfig(srf04_target="wall")
