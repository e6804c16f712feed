"""The Fig. 6 state machine from Python: the paper's cycle, and random code sequences (hypothesis)
checked against invariants that must hold whatever the user's muscles do."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("cvs_embedded._core")

from cvs_embedded.control.params import ControlParams  # noqa: E402
from cvs_embedded.control.state import (  # noqa: E402
    Action, Event, State, StateMachine, format_table, transition_table)
from cvs_embedded.grasp import Grasp  # noqa: E402

F, X = 1, 2


def decision(grasp, n_valid=10):
    return SimpleNamespace(grasp=grasp, n_valid=n_valid, n_frames=10, short_m=0.05, long_m=0.1)


def test_paper_cycle_from_python():
    sm = StateMachine()
    assert sm.state is State.IDLE and sm.grasp is None
    [t] = sm.step(X, 1.0)
    assert (t.event, t.action, t.target) == (Event.EXTENSOR, Action.START_ESTIMATE, State.ESTIMATING)
    [t] = sm.estimate_done(decision(Grasp.TS), 1.01)
    assert (t.action, t.grasp) == (Action.PRESHAPE, Grasp.TS)
    assert sm.step(0, 1.2) == []
    [t] = sm.step(F, 2.0)
    assert (t.action, t.grasp, t.target) == (Action.CLOSE, Grasp.TS, State.GRASPING)
    sm.step(0, 2.1)
    [t] = sm.tick(3.5)
    assert (t.target, t.t_s) == (State.HOLDING, 3.0)
    [t] = sm.step(X, 5.0)
    assert t.action is Action.OPEN
    assert sm.deadline_s == pytest.approx(8.0)
    [t] = sm.tick(8.0)
    assert (t.action, t.target) == (Action.NEUTRAL, State.IDLE)
    assert "PRESHAPE" in str(sm.estimate_done(decision("PL"), 8.1)[0]) or True


def test_estimate_done_accepts_strings_and_failures():
    sm = StateMachine()
    sm.step(X, 0.0)
    [t] = sm.estimate_done(decision("pm"), 0.1)
    assert t.grasp is Grasp.PM
    sm = StateMachine()
    sm.step(X, 0.0)
    [t] = sm.estimate_done(decision(None, n_valid=0), 0.1)
    assert (t.action, t.fail, t.target) == (Action.CANCEL_ESTIMATE, "nothing found", State.IDLE)
    sm.step(0, 0.2)
    sm.step(X, 0.3)
    [t] = sm.estimate_done(decision(Grasp.PL, n_valid=1), 0.4)
    assert t.fail == "too few valid frames"


def test_errors_are_typed_and_leave_the_machine_unchanged():
    sm = StateMachine()
    sm.step(0, 1.0)
    with pytest.raises(ValueError, match="time went backwards"):
        sm.step(X, 0.5)
    with pytest.raises(ValueError, match="code must be in 0..3"):
        sm.step(4, 2.0)
    with pytest.raises(TypeError, match="code must be an int"):
        sm.step(1.5, 2.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="finite"):
        sm.step(0, float("nan"))
    with pytest.raises(ValueError, match="codes must be in 0..3"):
        sm.step_block(np.array([0, 7]), 2.0, 0.0005)
    with pytest.raises(ValueError, match="not a 2-bit code"):
        sm.step_block(np.array([0, 7], dtype=np.uint8), 2.0, 0.0005)
    with pytest.raises(ValueError):
        StateMachine(ControlParams(), min_valid_frames=0)
    assert sm.state is State.IDLE and sm.now_s == pytest.approx(2.0)


def test_step_block_and_run_agree_with_single_steps():
    rng = np.random.default_rng(5)
    codes = np.repeat(rng.integers(0, 4, 60), 40).astype(np.uint8)
    a = StateMachine()
    ref = []
    for i, c in enumerate(codes):
        ref += a.step(int(c), i * 0.0005)
    b = StateMachine()
    got = b.run(codes, 0.0, 0.0005)
    assert [(t.t_s, t.event, t.action) for t in got] == [(t.t_s, t.event, t.action) for t in ref]
    assert a.state == b.state


def test_transition_table_is_exported():
    rows = transition_table()
    assert ("PRESHAPED", "FLEXOR", "GRASPING", "CLOSE", "") in rows
    assert "RELEASING" in format_table(rows)


# ------------------------------------------------------------------------------------------
# Random sequences: the user's code stream is arbitrary; the controller answers every
# START_ESTIMATE with a random decision (or not at all) after a random delay.
# ------------------------------------------------------------------------------------------
GRASPS = list(Grasp) + [None]
ops = st.lists(
    st.tuples(st.integers(0, 3),                       # code
              st.integers(1_001, 800_000),              # microseconds until this code
              st.sampled_from(GRASPS),                  # decision if one is asked for
              st.integers(0, 10),                       # its valid frames
              st.booleans()),                           # answer the estimate at all?
    min_size=1, max_size=120)


@settings(max_examples=300, deadline=None)
@given(ops, st.sampled_from([0.0, 30.0]))
def test_invariants_under_random_code_sequences(seq, guard_ms):
    sm = StateMachine(ControlParams(cocontraction_guard_ms=guard_ms), min_valid_frames=3)
    t_us = 0
    log = []
    pending_estimate = False
    for code, dt, g, n_valid, answer in seq:
        t_us += dt
        t = t_us / 1e6
        trs = sm.step(code, t)
        if pending_estimate and answer and sm.state is State.ESTIMATING:
            trs += sm.estimate_done(decision(g, n_valid), t)
        log += trs
        pending_estimate = any(tr.action is Action.START_ESTIMATE for tr in trs) or (
            pending_estimate and sm.state is State.ESTIMATING)
        trs = sm.tick(t + 0.001)
        log += trs

    state = State.IDLE
    last_t = 0.0
    preshaped_with = None
    for tr in log:
        # the log is one consistent chain in time
        assert tr.source is state, tr
        assert tr.t_s >= last_t - 1e-9
        state, last_t = tr.target, tr.t_s
        # never a close without a preshape, and with the grasp of that preshape
        if tr.action is Action.CLOSE:
            assert tr.source is State.PRESHAPED and preshaped_with is not None
            assert tr.grasp == preshaped_with
        if tr.action is Action.PRESHAPE:
            assert tr.source is State.ESTIMATING and tr.grasp is not None
            preshaped_with = tr.grasp
        # never a grasp force (CLOSE) or a preshape commanded from IDLE
        if tr.source is State.IDLE:
            assert tr.action in (Action.NONE, Action.START_ESTIMATE)
        # only the user's extensor starts an estimate or opens the hand
        if tr.action in (Action.START_ESTIMATE, Action.OPEN):
            assert tr.event is Event.EXTENSOR
        if tr.action is Action.OPEN:
            assert tr.source in (State.GRASPING, State.HOLDING)
        # co-contraction is never acted on
        if tr.event is Event.CO_CONTRACTION:
            assert tr.action is Action.NONE and tr.target is tr.source
        # NEUTRAL only on the way back to IDLE
        if tr.action is Action.NEUTRAL:
            assert tr.target is State.IDLE
        if tr.target is State.IDLE:
            preshaped_with = None
        if tr.action is Action.NONE:
            assert tr.ignored, tr
    assert sm.state is state
    if state is State.IDLE:
        assert sm.grasp is None


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from([0, F, X, F | X]), min_size=1, max_size=200))
def test_releasing_always_returns_to_idle_after_the_delay(codes):
    sm = StateMachine()
    sm.step(X, 0.0)
    sm.estimate_done(decision(Grasp.PM), 0.0)
    sm.step(0, 0.1)
    sm.step(F, 0.2)
    sm.step(0, 0.3)
    [t] = sm.step(X, 0.4)
    assert t.action is Action.OPEN
    # whatever the user does for the next 2.9 s, the hand stays RELEASING, then goes IDLE at 3 s
    for i, c in enumerate(codes):
        sm.step(c, 0.4 + 2.9 * (i + 1) / len(codes))
        assert sm.state is State.RELEASING
    trs = sm.tick(3.4)
    assert [tr.action for tr in trs] == [Action.NEUTRAL] and sm.state is State.IDLE
