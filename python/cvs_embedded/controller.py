"""The shared controller of the paper: EMG -> state machine -> vision decision -> hand commands.

It wires an :class:`~cvs_embedded.io.base.EmgSource`, a camera (:class:`FrameSource`), an ultrasound
ranger (:class:`DistanceSource`), the vision core, the Fig. 6 state machine and a hand driver
(anything with ``neutral()``, ``preshape(grasp)``, ``close(grasp)``, ``open()``, e.g.
:class:`cvs_embedded.hand.Hand`), and logs every event with its timestamps.

Time is the EMG sample clock: ``step()`` reads one block, and everything in it happens at the time of
its samples. Two estimation modes (``[control] mode``):

* ``rolling`` (default): while the user aims, every camera frame is measured and kept in a ring of the
  latest ``rolling_frames`` measurements; at the trigger the median of the recent valid ones decides
  at once, so the preshape command leaves within milliseconds of the trigger.
* ``paper``: the paper's procedure: after the trigger, ``paper_frames`` frames are taken (one per
  ``paper_frame_period_s``, the paper's 0.3 s of processing per frame) and their median decides.
"""
from __future__ import annotations

import collections
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Deque, Optional, Protocol

import numpy as np

from . import _core
from .config import Config, load_config
from .control.emg import EmgDecoder
from .control.params import ControlParams, EmgParams
from .control.state import Action, State, StateMachine, Transition
from .grasp import Grasp, rule_table, select_grasp
from .io.base import DistanceSource, EmgSource, FrameSource, Ping

__all__ = ["Controller", "EventLog", "Estimate", "TriggerLatency", "HandPort"]


class HandPort(Protocol):
    """What the controller needs from a hand (``cvs_embedded.hand.Hand`` provides it)."""

    def neutral(self) -> Any: ...
    def preshape(self, grasp: Any) -> Any: ...
    def close(self, grasp: Any) -> Any: ...
    def open(self) -> Any: ...


@dataclass(frozen=True)
class Estimate:
    """The decision handed to the state machine (same fields as ``cvs_embedded.Decision``)."""

    grasp: Optional[Grasp]
    short_m: float
    long_m: float
    n_valid: int
    n_frames: int


@dataclass
class TriggerLatency:
    """From the EMG sample whose code rose (the trigger) to the preshape command on the wire."""

    mode: str
    trigger_t_s: float          # EMG time of the trigger sample
    decided_t_s: float          # EMG time at which the decision was handed over
    wire_latency_s: float       # trigger sample -> last byte of the preshape command (see below)
    grasp: Optional[str] = None
    sample_age_s: float = 0.0   # the trigger sample's age when its block reached the controller
    host_s: float = 0.0         # host time: block handed over -> last byte of the preshape frame

    # wire_latency_s = (decided_t_s - trigger_t_s)                 waiting for frames (paper mode)
    #                + (host time at the last byte - host time at which the block with the
    #                   trigger sample was handed to the controller)
    #                + age of the trigger sample in its block ((n - 1 - k) / fs)


@dataclass
class EventLog:
    """Every event with the EMG-clock time ``t_s`` and the host time ``host_s`` (perf_counter).

    ``max_events`` bounds the memory of a long session: beyond it the older half is dropped (a
    recorder or a sink keeps the full history)."""

    events: list[dict] = field(default_factory=list)
    sinks: list[Callable[[dict], None]] = field(default_factory=list)
    max_events: Optional[int] = None

    def add(self, t_s: float, kind: str, **data: Any) -> dict:
        e = {"t_s": float(t_s), "host_s": time.perf_counter(), "kind": kind, **data}
        self.events.append(e)
        if self.max_events is not None and len(self.events) > self.max_events:
            del self.events[: len(self.events) // 2]
        for s in self.sinks:
            s(e)
        return e

    def of(self, kind: str) -> list[dict]:
        return [e for e in self.events if e["kind"] == kind]


@dataclass(frozen=True)
class _WarmMeasurement:
    found: bool = True
    short_m: float = 0.05
    long_m: float = 0.10
    distance_m: float = 0.30
    truncated: bool = False


@dataclass
class _Timed:
    t_s: float
    m: Any  # a cvs_embedded.vision.Measurement (or None when there was no distance)


class Controller:
    def __init__(self, *, emg: EmgSource, vision: Any, hand: Any, camera: Optional[FrameSource] = None,
                 ultrasound: Optional[DistanceSource] = None, config: Config | str | None = None,
                 mode: Optional[str] = None, emg_params: Optional[EmgParams] = None,
                 log: Optional[EventLog] = None, recorder: Any = None, send_neutral: bool = True):
        cfg = load_config(config)
        self.config = cfg
        self.cp: ControlParams = cfg.control
        self.ep: EmgParams = emg_params or cfg.emg
        self.mode = mode or self.cp.mode
        if self.mode not in ("rolling", "paper"):
            raise ValueError(f"mode must be 'rolling' or 'paper', got {self.mode!r}")
        if abs(emg.sample_rate_hz - self.ep.sample_rate_hz) > 1e-6:
            raise ValueError(f"EMG source runs at {emg.sample_rate_hz} Hz but [emg] sample_rate_hz is "
                             f"{self.ep.sample_rate_hz}")
        self.emg, self.vision, self.hand, self.camera, self.ultrasound = emg, vision, hand, camera, ultrasound
        self.recorder = recorder
        self.log = log or EventLog()
        self.decoder = EmgDecoder(self.ep)
        self.min_valid = cfg.vision.min_valid_frames
        self.sm: Optional[StateMachine] = None
        self.now_s = 0.0
        #: the time of the frame or reading being taken (simulated and replayed sources use it as their clock)
        self.perceive_t_s = 0.0
        self._fs = self.ep.sample_rate_hz
        self._n = self.ep.block_samples
        self._ring: Deque[_Timed] = collections.deque(maxlen=self.cp.rolling_frames)
        self._collect: Optional[list[_Timed]] = None
        self._collect_started = 0.0
        self._next_frame_t = 0.0
        self._next_ping_t = 0.0
        self._last_ping: Optional[Ping] = None
        self._trigger: Optional[tuple[float, float, int]] = None  # (t, host time of its block, age samples)
        self.latencies: list[TriggerLatency] = []
        self.last_code = 0
        self.last_mav = (0.0, 0.0)
        self._send_neutral = send_neutral
        self._host_block = 0.0
        self._frame_period = 1.0 / self.cp.frame_rate_hz
        # warm the decision path now, not at the first trigger (rule table, median, grasp selection)
        rule_table(cfg)
        self._decide([])
        self._decide([_Timed(0.0, _WarmMeasurement())] * self.min_valid)

    # ----------------------------------------------------------------------------------------
    @property
    def state(self) -> State:
        return self.sm.state if self.sm is not None else State.IDLE

    def _start(self, t0: float) -> None:
        self.sm = StateMachine(self.cp, min_valid_frames=self.min_valid, t0_s=t0)
        self.now_s = t0
        self._next_frame_t = t0
        self._next_ping_t = t0
        self.log.add(t0, "start", mode=self.mode, state=State.IDLE.name)
        if self._send_neutral:
            self._command(t0, Action.NEUTRAL, None)

    def step(self) -> list[Transition]:
        """Read and process one EMG block; returns the state transitions it caused."""
        t0, block = self.emg.read(self._n)
        host_block = time.perf_counter()
        self._host_block = host_block
        if self.sm is None:
            self._start(t0)
        if self.recorder is not None:
            self.recorder.emg(t0, block)
        codes, mav = self.decoder.process(block, with_mav=True)
        self.last_mav = (float(mav[-1, 0]), float(mav[-1, 1]))
        dt = 1.0 / self._fs
        self._perceive(t0)
        out: list[Transition] = []
        i = 0
        n = len(codes)
        while i < n:
            k, trs = self.sm.step_block(codes[i:], t0 + i * dt, dt)
            sample = i + k - 1
            i += k
            for tr in trs:
                out.append(tr)
                self._on_transition(tr, host_block, age=(n - 1 - sample))
        self.last_code = int(codes[-1]) if n else self.last_code
        self.now_s = t0 + n * dt
        # timers between samples, and paper-mode collection
        for tr in self.sm.tick(self.now_s):
            out.append(tr)
            self._on_transition(tr, host_block, age=0)
        self._perceive(self.now_s)
        return out

    def run(self, duration_s: float) -> None:
        end = None
        while True:
            self.step()
            if end is None:
                end = self.now_s + duration_s
            if self.now_s >= end:
                return

    # ----------------------------------------------------------------------------------------
    # perception: distance pings, frames, measurements
    # ----------------------------------------------------------------------------------------
    def _ping(self, t: float) -> None:
        if self.ultrasound is None or t < self._next_ping_t:
            return
        self.perceive_t_s = t
        p = self.ultrasound.read()
        self._last_ping = p
        self._next_ping_t = t + self.cp.ultrasound_period_s
        if self.recorder is not None:
            self.recorder.distance(t, p.distance_m, p.echo_s)

    def _wants_frames(self) -> bool:
        if self.mode == "rolling":
            return self.state in (State.IDLE, State.ESTIMATING, State.PRESHAPED)
        return self._collect is not None

    def _perceive(self, t: float) -> None:
        self._ping(t)
        if self.camera is None or not self._wants_frames() or t < self._next_frame_t:
            return
        period = self._frame_period
        if self.mode == "paper":
            period = max(period, self.cp.paper_frame_period_s)
        self._next_frame_t = t + period
        self.perceive_t_s = t
        frame = self.camera.read()
        if frame is None:
            return
        if self.recorder is not None:
            self.recorder.frame(t, frame.image)
        dist = None if self._last_ping is None else self._last_ping.distance_m
        m = None if dist is None else self._measure(frame.image, dist)
        item = _Timed(t, m)
        self.log.add(t, "measurement", found=bool(m is not None and m.found),
                     short_m=None if m is None else m.short_m, long_m=None if m is None else m.long_m,
                     distance_m=dist, reason="no distance" if m is None else m.reason)
        if self.mode == "rolling":
            self._ring.append(item)
        elif self._collect is not None:
            self._collect.append(item)
            if len(self._collect) >= self.cp.paper_frames:
                est = self._decide(self._collect)
                self._collect = None
                self._deliver(est, t)

    def _measure(self, image: np.ndarray, distance_m: float):
        lo, hi = self.config.vision.distance_min_m, self.config.vision.distance_max_m
        if not lo <= distance_m <= hi:
            return None
        return self.vision.measure(image, distance_m)

    def _decide(self, items) -> Estimate:
        valid = [x.m for x in items if x.m is not None and x.m.found]
        n_valid = len(valid)
        if n_valid == 0 or n_valid < self.min_valid:
            return Estimate(None, 0.0, 0.0, n_valid, len(items))
        shorts = [m.short_m for m in valid]
        longs = [m.long_m for m in valid]
        if self.config.vision.distance_consensus and len(valid) >= 3:
            # a frame measured at an echo from behind the target is sized at the wrong distance:
            # scale it to the distance the frames agree on (the pinhole size is linear in it)
            ok, d_c, _, agree = _core.distance_consensus([m.distance_m for m in valid],
                                                        self.config.vision.distance_min_m,
                                                        self.config.vision.distance_max_m)
            if ok:
                for i, m in enumerate(valid):
                    if not agree[i] and m.distance_m > 0:
                        shorts[i] *= d_c / m.distance_m
                        longs[i] *= d_c / m.distance_m
        whole = [not m.truncated for m in valid]
        if _core.MEDIAN_MIN_WHOLE <= sum(whole) < n_valid:
            # the frames whose region reached the border leaked (cvs::MedianFilter, median.hpp)
            shorts = [x for x, w in zip(shorts, whole) if w]
            longs = [x for x, w in zip(longs, whole) if w]
        s = float(np.median(shorts))
        l = float(np.median(longs))
        try:
            g = select_grasp(min(s, l), max(s, l), self.config)
        except ValueError:
            g = None
        return Estimate(g, s, l, n_valid, len(items))

    def _rolling_estimate(self, t: float) -> Estimate:
        recent = [x for x in self._ring if t - self.cp.rolling_max_age_s <= x.t_s <= t]
        return self._decide(recent)

    # ----------------------------------------------------------------------------------------
    # actions
    # ----------------------------------------------------------------------------------------
    def _deliver(self, est: Estimate, t: float) -> None:
        self.log.add(t, "estimate", mode=self.mode, grasp=None if est.grasp is None else str(est.grasp),
                     short_m=est.short_m, long_m=est.long_m, n_valid=est.n_valid, n_frames=est.n_frames)
        for tr in self.sm.estimate_done(est, max(t, self.sm.now_s)):
            self._on_transition(tr, None, 0, decided_t=t)

    def _on_transition(self, tr: Transition, host_block: Optional[float], age: int,
                       decided_t: Optional[float] = None) -> None:
        self.log.add(tr.t_s, "transition", source=tr.source.name, target=tr.target.name, event=tr.event.name,
                     action=tr.action.name, grasp=None if tr.grasp is None else str(tr.grasp),
                     ignored=tr.ignored or None, fail=tr.fail or None)
        if self.recorder is not None:
            self.recorder.event(tr.t_s, "transition", source=tr.source.name, target=tr.target.name,
                                event=tr.event.name, action=tr.action.name,
                                grasp=None if tr.grasp is None else str(tr.grasp))
        a = tr.action
        if a is Action.START_ESTIMATE:
            self._trigger = (tr.t_s, host_block if host_block is not None else time.perf_counter(), age)
            if self.mode == "rolling":
                self._deliver(self._rolling_estimate(tr.t_s), tr.t_s)
            else:
                self._collect = []
                self._collect_started = tr.t_s
                self._next_frame_t = tr.t_s
                self._perceive(tr.t_s)
        elif a is Action.CANCEL_ESTIMATE:
            self._collect = None
            self._trigger = None
        elif a is Action.PRESHAPE:
            self._command(tr.t_s, a, tr.grasp)
            if self._trigger is not None:
                t_trig, host0, age_samples = self._trigger
                sent = getattr(self.hand, "last_sent_at", None)
                host_done = sent if isinstance(sent, float) else time.perf_counter()
                wait = (decided_t if decided_t is not None else tr.t_s) - t_trig
                age = age_samples / self._fs
                # in paper mode the block that completes the collection is a later one: count the
                # host time of that block only (the wait covers the time in between)
                host = host_done - (self._host_block if self.mode == "paper" else host0)
                lat = TriggerLatency(self.mode, t_trig, t_trig + wait, wait + host + age,
                                     None if tr.grasp is None else str(tr.grasp), sample_age_s=age, host_s=host)
                self.latencies.append(lat)
                self.log.add(tr.t_s, "latency", mode=self.mode, wire_latency_s=lat.wire_latency_s,
                             wait_s=wait, sample_age_s=age, host_s=host, grasp=lat.grasp)
                self._trigger = None
        elif a in (Action.CLOSE, Action.OPEN, Action.NEUTRAL):
            self._command(tr.t_s, a, tr.grasp)

    def _command(self, t: float, action: Action, grasp: Optional[Grasp]) -> None:
        try:
            if action is Action.PRESHAPE:
                self.hand.preshape(str(grasp))
            elif action is Action.CLOSE:
                self.hand.close(str(grasp))
            elif action is Action.OPEN:
                self.hand.open()
            elif action is Action.NEUTRAL:
                self.hand.neutral()
            self.log.add(t, "command", action=action.name, grasp=None if grasp is None else str(grasp))
            if self.recorder is not None:
                self.recorder.event(t, "command", action=action.name, grasp=None if grasp is None else str(grasp))
        except Exception as exc:  # a hand error must not kill the control loop: log, go safe
            from .hand.errors import HandError

            if not isinstance(exc, HandError):
                raise
            self.log.add(t, "hand_error", action=action.name, error=str(exc))
            if self.sm is not None and self.sm.state is not State.IDLE:
                for tr in self.sm.reset(max(t, self.sm.now_s)):
                    self.log.add(tr.t_s, "transition", source=tr.source.name, target=tr.target.name,
                                 event=tr.event.name, action=tr.action.name, grasp=None, ignored=None, fail=None)
