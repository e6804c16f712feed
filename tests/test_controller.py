"""The controller end to end: virtual EMG, the synthetic scene, the vision core, the C++ state machine
and the hand driver talking to the firmware simulator as its own process over a pty."""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pytest

pytest.importorskip("cvs_embedded._core")

import cvs_embedded as cvs  # noqa: E402
from cvs_embedded.config import load_config  # noqa: E402
from cvs_embedded.control.params import EmgParams  # noqa: E402
from cvs_embedded.controller import Controller  # noqa: E402
from cvs_embedded.hand import Hand, Simulator, find_simulator  # noqa: E402
from cvs_embedded.io.record import Recorder, ReplayDistance, ReplayEmg, ReplayFrames, Session  # noqa: E402
from cvs_embedded.io.scene_sim import SceneCamera, SceneUltrasound, SyntheticScene, table2_objects  # noqa: E402
from cvs_embedded.io.virtual_user import SubjectProfile, VirtualEmg  # noqa: E402

try:
    find_simulator()
except FileNotFoundError:  # pragma: no cover
    if os.environ.get("CI"):  # CI builds the simulator: its absence is a failure, not a skip
        raise
    pytest.skip("cvs-firmware-sim not built (pip install . builds it)", allow_module_level=True)

CAM = cvs.Camera().scaled(320, 240)


@dataclass
class _M:
    """What Controller._decide reads of a measurement."""
    found: bool
    short_m: float
    long_m: float
    distance_m: float
    truncated: bool = False



PROFILE = SubjectProfile(flexor_gain_v=0.8, extensor_gain_v=0.8, noise_v=0.005, crosstalk=0.05, fatigue_per_s=0.0)
EMG = EmgParams(flexor_on=0.08, flexor_off=0.05, extensor_on=0.08, extensor_off=0.05)


@pytest.fixture(scope="module")
def hand():
    with Simulator(speed=1.0) as sim, Hand(sim.url, watchdog_ms=0) as h:
        yield h


def _rig(hand, mode="rolling", obj="Spray can", recorder=None, scene_target=True, cfg=None):
    cfg = load_config(cfg)
    user = VirtualEmg(PROFILE, seed=3)
    scene = SyntheticScene(CAM, seed=4)
    holder = {}
    clock = lambda: holder["c"].perceive_t_s  # noqa: E731
    ctl = Controller(emg=user, vision=cvs.Vision(CAM, cfg), hand=hand, camera=SceneCamera(scene, clock),
                     ultrasound=SceneUltrasound(scene, clock), config=cfg, mode=mode, emg_params=EMG,
                     recorder=recorder)
    holder["c"] = ctl
    if scene_target:
        o = next(x for x in table2_objects() if x.name == obj)
        scene.set_trial(o, 0.30, 0.0, 0.2, sonar_miss_p=0.0)
    return ctl, user


def _run_until(ctl, t):
    while ctl.now_s < t:
        ctl.step()


def _commands(ctl):
    return [(e["action"], e["grasp"]) for e in ctl.log.of("command")]


def test_rolling_cycle_drives_the_hand_through_the_paper_states(hand):
    ctl, user = _rig(hand)
    user.contract("extensor", 1.5)          # aim for 1.5 s, then trigger
    user.contract("flexor", 3.0)
    user.contract("extensor", 6.0)
    _run_until(ctl, 2.0)
    assert _commands(ctl) == [("NEUTRAL", None), ("PRESHAPE", "PS")]
    # the preshape reaches the grasp table's targets on the simulated hand
    hand.wait_settled(timeout_s=3.0)
    pos = hand.read_positions()
    assert np.allclose(pos, hand.grasp("PS").preshape_pct, atol=hand.link.position_tolerance_pct)
    _run_until(ctl, 10.0)
    assert [a for a, _ in _commands(ctl)] == ["NEUTRAL", "PRESHAPE", "CLOSE", "OPEN", "NEUTRAL"]
    assert _commands(ctl)[2] == ("CLOSE", "PS")
    states = [(e["source"], e["target"]) for e in ctl.log.of("transition") if e["source"] != e["target"]]
    assert states == [("IDLE", "ESTIMATING"), ("ESTIMATING", "PRESHAPED"), ("PRESHAPED", "GRASPING"),
                      ("GRASPING", "HOLDING"), ("HOLDING", "RELEASING"), ("RELEASING", "IDLE")]
    # timestamps never go back; the release delay is the configured 3 s
    ts = [e["t_s"] for e in ctl.log.events]
    assert ts == sorted(ts)
    opened = next(e["t_s"] for e in ctl.log.of("command") if e["action"] == "OPEN")
    idle = [e["t_s"] for e in ctl.log.of("command") if e["action"] == "NEUTRAL"][-1]
    assert idle - opened == pytest.approx(3.0, abs=1e-6)
    # the decision was ready at the trigger: rolling latency is host time only, no waiting for frames
    [lat] = ctl.latencies
    assert lat.mode == "rolling" and lat.decided_t_s == lat.trigger_t_s
    assert lat.host_s > 0 and 0 <= lat.sample_age_s < EMG.block_samples / EMG.sample_rate_hz
    assert lat.wire_latency_s == pytest.approx(lat.host_s + lat.sample_age_s)
    est = ctl.log.of("estimate")[0]
    assert est["n_valid"] >= 3 and est["grasp"] == "PS"


def test_paper_mode_takes_ten_frames_after_the_trigger(hand):
    ctl, user = _rig(hand, mode="paper", obj="Tennis ball")
    user.contract("extensor", 1.0)
    _run_until(ctl, 6.0)
    trig = next(e["t_s"] for e in ctl.log.of("transition") if e["action"] == "START_ESTIMATE")
    meas = [e for e in ctl.log.of("measurement") if e["t_s"] >= trig]
    est = ctl.log.of("estimate")[0]
    assert est["n_frames"] == 10 and est["grasp"] == "TM"
    assert len([m for m in meas if m["t_s"] <= est["t_s"]]) == 10
    # before the trigger nothing is measured in paper mode
    assert all(e["t_s"] >= trig for e in ctl.log.of("measurement"))
    [lat] = ctl.latencies
    assert lat.decided_t_s - lat.trigger_t_s == pytest.approx(9 * 0.3, abs=0.02)
    assert ("PRESHAPE", "TM") in _commands(ctl)


def test_nothing_in_view_is_a_failed_estimate_and_no_preshape(hand):
    ctl, user = _rig(hand, scene_target=False)
    user.contract("extensor", 1.0)
    user.contract("flexor", 2.0)            # a close attempt without preshape is ignored
    _run_until(ctl, 3.0)
    fails = [e for e in ctl.log.of("transition") if e["action"] == "CANCEL_ESTIMATE"]
    assert len(fails) == 1 and fails[0]["fail"] in ("nothing found", "too few valid frames")
    assert [a for a, _ in _commands(ctl)] == ["NEUTRAL"]
    ignored = [e for e in ctl.log.of("transition") if e["event"] == "FLEXOR"]
    assert ignored and ignored[0]["ignored"] == "no preshape"
    assert ctl.state.name == "IDLE"


def test_record_then_replay_gives_the_same_transitions(hand, tmp_path):
    cfg = load_config()
    with Recorder(tmp_path / "s", sample_rate_hz=2000.0) as rec:
        ctl, user = _rig(hand, recorder=rec, obj="Pen box 2")
        user.contract("extensor", 1.2)
        user.contract("flexor", 2.5)
        _run_until(ctl, 4.0)
    live = [(e["t_s"], e["event"], e["action"], e["grasp"]) for e in ctl.log.of("transition")]
    s = Session(tmp_path / "s")
    holder = {}
    clock = lambda: holder["c"].perceive_t_s  # noqa: E731
    rep = Controller(emg=ReplayEmg(s), vision=cvs.Vision(CAM, cfg), hand=hand,
                     camera=ReplayFrames(s, clock=clock), ultrasound=ReplayDistance(s, clock=clock),
                     config=cfg, emg_params=EMG)
    holder["c"] = rep
    with pytest.raises(EOFError):
        while True:
            rep.step()
    replayed = [(e["t_s"], e["event"], e["action"], e["grasp"]) for e in rep.log.of("transition")]
    assert replayed == live
    assert any(a == "PRESHAPE" for _, _, a, _ in live)
    recorded = [e for e in s.events() if e["kind"] == "command"]
    assert [e["action"] for e in recorded] == ["NEUTRAL", "PRESHAPE", "CLOSE"]


def test_controller_rejects_mismatched_configuration(hand):
    user = VirtualEmg(PROFILE, sample_rate_hz=1000.0)
    with pytest.raises(ValueError, match="1000.0 Hz"):
        Controller(emg=user, vision=None, hand=hand)
    with pytest.raises(ValueError, match="mode"):
        Controller(emg=VirtualEmg(PROFILE), vision=None, hand=hand, mode="fast")


def test_rolling_decision_rescales_frames_measured_at_a_wall_echo():
    # the decision itself: four frames read the target at 0.50 m, three read the wall at 0.86 m and
    # are sized 1.72 times too large; the consensus scales them back before the median
    from cvs_embedded.controller import _Timed

    ctl = Controller(emg=VirtualEmg(PROFILE), vision=None, hand=None)
    right = [_M(True, 0.060, 0.061, 0.50) for _ in range(4)]
    wall = [_M(True, 0.060 * 0.86 / 0.50, 0.061 * 0.86 / 0.50, 0.86) for _ in range(5)]
    est = ctl._decide([_Timed(float(i), m) for i, m in enumerate(right + wall)])
    assert est.short_m == pytest.approx(0.060, rel=1e-3)
    assert str(est.grasp) == "TM"
    off = Controller(emg=VirtualEmg(PROFILE), vision=None, hand=None,
                     config={"vision": {"distance_consensus": False}})
    est_off = off._decide([_Timed(float(i), m) for i, m in enumerate(right + wall)])
    assert est_off.short_m > 0.09  # the wall's frames are the majority


def test_rolling_decision_leaves_out_frames_at_the_border_as_the_core_does():
    # three frames of a rubber 2 x 3 cm, seven of the cloth it leaked into, which reach the frame's
    # border: the whole frames decide, in the controller's median as in Vision.estimate's
    # (cvs::MedianFilter); two whole frames of ten do not
    from cvs_embedded import _core
    from cvs_embedded.controller import _Timed

    ctl = Controller(emg=VirtualEmg(PROFILE), vision=None, hand=None)
    assert _core.MEDIAN_MIN_WHOLE == 3

    def frames(whole):
        return [_Timed(float(i), _M(True, 0.02, 0.03, 0.5) if i < whole else _M(True, 0.16, 0.58, 0.5, truncated=True))
                for i in range(10)]

    est = ctl._decide(frames(3))
    assert (est.short_m, est.long_m, str(est.grasp), est.n_valid) == (0.02, 0.03, "B", 10)
    est = ctl._decide(frames(2))
    assert est.short_m == pytest.approx(0.16) and str(est.grasp) == "PL"
    assert ctl._decide(frames(0)).short_m == pytest.approx(0.16)  # all at the border: all count
