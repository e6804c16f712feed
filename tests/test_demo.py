"""The demo end to end (a few trials over the firmware simulator's pty) and the bench CLI."""
from __future__ import annotations

import json
import os
import sys

import pytest

pytest.importorskip("cvs_embedded._core")

from cvs_embedded.cli import main  # noqa: E402
from cvs_embedded.config import load_config  # noqa: E402
from cvs_embedded.demo import (TrialResult, _functional, contact_positions, format_table,  # noqa: E402
                               grasp_fits, summarise)
from cvs_embedded.hand import find_simulator  # noqa: E402
from cvs_embedded.io.scene_sim import table2_objects  # noqa: E402


def _have_sim() -> bool:
    try:
        find_simulator()
        return True
    except FileNotFoundError:  # pragma: no cover
        if os.environ.get("CI"):  # CI builds the simulator: its absence is a failure, not a skip
            raise
        return False


needs_sim = pytest.mark.skipif(not _have_sim(), reason="cvs-firmware-sim not built")


@needs_sim
def test_demo_runs_closed_loop_over_the_pty(tmp_path, capsys):
    rc = main(["demo", "--subjects", "1", "--trials", "3", "--speed", "10", "--seed", "2", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    assert "firmware simulator /dev/pts/" in out
    assert "paper       612" in out and "all           3" in out
    rep = json.loads((tmp_path / "results.json").read_text())
    trials = rep["modes"]["rolling"]["trials"]
    assert len(trials) == 3
    for t in trials:
        assert t["attempts"] >= 1
        if t["estimated"] is not None:
            # host time: its size is the benchmark's business (bench_trigger.py), not a test's
            assert t["latency_s"] is not None and t["latency_s"] > 0
            assert 0.02 < t["detect_delay_s"] < 0.3   # EMG time: MAV window + debounce
        if t["accomplished"]:
            assert 3.0 < t["time_s"] < 30.0
    assert (tmp_path / "demo_rolling.png").stat().st_size > 10_000
    s = rep["modes"]["rolling"]["summary"]["all"]
    assert s["trials"] == 3


def test_fit_and_contact_model():
    cfg = load_config()
    objs = {o.name: o for o in table2_objects()}
    # every object fits its own grasp, a larger size of the same type, but not a smaller one
    for o in objs.values():
        assert grasp_fits(o.grasp, o, cfg), o
    assert grasp_fits("PL", objs["Big cup"], cfg)
    assert not grasp_fits("LS", objs["Pen box 2"], cfg)
    assert not grasp_fits("B", objs["Big bottle"], cfg)
    c = contact_positions("TM", objs["Tennis ball"], cfg, [30, 35, 35, 90, 90, 70], [35, 30, 30, 0, 0, 25])
    assert c[3] is None and c[4] is None and c[5] is None
    assert all(p0 < c[i] < 100 for i, p0 in ((0, 30), (1, 35), (2, 35)))
    assert _functional("PM", "PL") and not _functional("PL", "PM") and _functional("B", "TS")
    assert not _functional("LM", None)


def test_summary_and_table():
    rs = [TrialResult("S01", 1, i + 1, "x", "PM", "PM" if i else "PS", bool(i), bool(i), i != 2, 10.0 + i,
                      0.004 + i * 0.001, 0.07, 1) for i in range(4)]
    s = summarise(rs)
    assert s["all"]["estimation_pct"] == 75.0 and s["all"]["accomplished_pct"] == 75.0
    assert s["all"]["time_s"] == 11.0  # median over accomplished trials (10, 11, 13)
    assert s["S01"]["latency_ms"] == pytest.approx(5.5)
    t = format_table(s, "rolling")
    assert "S01" in t and "paper" in t and "4000" in t


def test_calibrate_cli_writes_a_loadable_config_and_keeps_other_sections(tmp_path, capsys):
    tomllib = pytest.importorskip("tomllib" if sys.version_info >= (3, 11) else "tomli")
    out = tmp_path / "s05.toml"
    out.write_text('[control]\nmode = "paper"\n')
    assert main(["calibrate", "--simulate", "S05", "--out", str(out)]) == 0
    data = tomllib.loads(out.read_text())
    assert data["control"]["mode"] == "paper"
    cfg = load_config(out)
    assert cfg.control.mode == "paper"
    assert 0 < cfg.emg.flexor_off < cfg.emg.flexor_on < 1.0
    assert "wrote" in capsys.readouterr().out
    assert main(["calibrate", "--simulate", "S99", "--out", str(out)]) == 2
    assert "unknown subject" in capsys.readouterr().err


def test_run_check_reports_each_device(tmp_path, capsys):
    rc = main(["run", "--check", "--daq", "Dev1", "--camera", str(tmp_path / "none.avi"), "--hand", "/dev/nonexistent"])
    out = capsys.readouterr().out
    assert rc == 1
    assert "EMG Dev1/ai0,ai1" in out and "FAIL" in out
    # with nidaqmx installed (the test extra) NI's driver is what is missing here; without it, the package
    assert "driver not found" in out or "needs the nidaqmx package" in out
    assert "video file not found" in out and "cannot open hand port" in out
    assert main(["run"]) == 2
    assert "--camera, --daq and --hand" in capsys.readouterr().err


@needs_sim
def test_run_replays_a_recorded_session(tmp_path, capsys):
    from cvs_embedded.hand import Hand, Simulator
    from test_controller import EMG, _rig, _run_until  # noqa: F401 - reuse the rig
    from cvs_embedded.io.record import Recorder

    with Simulator() as sim, Hand(sim.url, watchdog_ms=0) as hand, Recorder(tmp_path / "rec") as rec:
        ctl, user = _rig(hand, recorder=rec, obj="Lego element")
        user.contract("extensor", 1.0)
        _run_until(ctl, 2.0)
    cfg = tmp_path / "thr.toml"
    cfg.write_text(f"[emg]\nflexor_on = {EMG.flexor_on}\nflexor_off = {EMG.flexor_off}\n"
                   f"extensor_on = {EMG.extensor_on}\nextensor_off = {EMG.extensor_off}\n")
    capsys.readouterr()
    assert main(["run", "--replay", str(tmp_path / "rec"), "--hand", "none", "--config", str(cfg)]) == 0
    out = capsys.readouterr().out
    assert "IDLE --EXTENSOR--> ESTIMATING START_ESTIMATE" in out
    assert "hand (not connected): preshape TS" in out
    assert "end of the recorded session" in out
