"""The paper's Fig. 6 state machine, stepped from Python (the C++ ``cvs::StateMachine``).

Times are seconds on the caller's clock (converted to integer microseconds for the core). Every call
returns the transitions taken, each with the action to carry out::

    sm = StateMachine(cfg.control, min_valid_frames=cfg.vision.min_valid_frames, t0_s=0.0)
    for tr in sm.step(code, t_s):
        if tr.action is Action.START_ESTIMATE: ...
"""
from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from ..grasp import Grasp, grasp_from_index
from .params import ControlParams

__all__ = ["State", "Event", "Action", "Transition", "StateMachine", "transition_table", "US"]

US = 1_000_000


class State(enum.Enum):
    IDLE = 0
    ESTIMATING = 1
    PRESHAPED = 2
    GRASPING = 3
    HOLDING = 4
    RELEASING = 5


class Event(enum.Enum):
    EXTENSOR = 0
    FLEXOR = 1
    CO_CONTRACTION = 2
    ESTIMATE_OK = 3
    ESTIMATE_FAILED = 4
    TIMEOUT = 5
    RESET = 6


class Action(enum.Enum):
    NONE = 0
    START_ESTIMATE = 1
    CANCEL_ESTIMATE = 2
    PRESHAPE = 3
    CLOSE = 4
    OPEN = 5
    NEUTRAL = 6


_IGNORED = ["", "no preshape", "repeated trigger", "co-contraction", "releasing", "stale", "settled"]
_FAIL = ["", "nothing found", "too few valid frames", "no grasp", "timeout"]


@dataclass(frozen=True)
class Transition:
    t_s: float
    source: State
    target: State
    event: Event
    action: Action
    grasp: Grasp | None = None
    ignored: str = ""   # why an event produced no action
    fail: str = ""      # why an estimate failed

    def __str__(self) -> str:
        s = f"{self.source.name} --{self.event.name}--> {self.target.name}: {self.action.name}"
        if self.grasp is not None:
            s += f" {self.grasp}"
        if self.ignored:
            s += f" [ignored: {self.ignored}]"
        if self.fail:
            s += f" ({self.fail})"
        return s


def _v(e: Any) -> int:
    return int(getattr(e, "value", e))


def _convert(t: Any) -> Transition:
    return Transition(
        t_s=t.t_us / US, source=State(_v(t.source)), target=State(_v(t.target)), event=Event(_v(t.event)),
        action=Action(_v(t.action)), grasp=grasp_from_index(int(t.grasp)),
        ignored=_IGNORED[_v(t.ignored)], fail=_FAIL[_v(t.fail)])


def _us(t_s: float, name: str = "t_s") -> int:
    if isinstance(t_s, bool) or not isinstance(t_s, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name} must be a time in seconds, got {type(t_s).__name__}")
    if not np.isfinite(t_s):
        raise ValueError(f"{name} must be finite, got {t_s!r}")
    return int(round(float(t_s) * US))


class StateMachine:
    """IDLE -> ESTIMATING -> PRESHAPED -> GRASPING -> HOLDING -> RELEASING -> IDLE (``cvs::StateMachine``)."""

    def __init__(self, params: ControlParams | None = None, *, min_valid_frames: int = 3, t0_s: float = 0.0):
        from .. import _core

        p = params or ControlParams()
        self.params = p
        self._sm = _core.StateMachine(
            release_delay_us=_us(p.release_delay_s), grasp_settle_us=_us(p.grasp_settle_s),
            estimate_timeout_us=_us(p.estimate_timeout_s),
            cocontraction_guard_us=_us(p.cocontraction_guard_ms / 1000.0),
            min_valid_frames=min_valid_frames, t0_us=_us(t0_s, "t0_s"))

    @property
    def state(self) -> State:
        return State(_v(self._sm.state))

    @property
    def grasp(self) -> Grasp | None:
        return grasp_from_index(int(self._sm.grasp))

    @property
    def now_s(self) -> float:
        return self._sm.now_us / US

    @property
    def deadline_s(self) -> float | None:
        d = self._sm.deadline_us
        return None if d < 0 else d / US

    def step(self, code: int, t_s: float) -> list[Transition]:
        """Feed the 2-bit code valid at ``t_s``."""
        if isinstance(code, bool) or not isinstance(code, (int, np.integer)):
            raise TypeError(f"code must be an int in 0..3, got {type(code).__name__}")
        return [_convert(t) for t in self._sm.step(int(code), _us(t_s))]

    def step_block(self, codes: Any, t0_s: float, dt_s: float) -> tuple[int, list[Transition]]:
        """Step ``codes[i]`` at ``t0_s + i*dt_s`` up to and including the first sample with a
        transition; returns (samples consumed, transitions)."""
        arr = np.asarray(codes)
        if arr.ndim != 1:
            raise ValueError(f"codes must be 1-D, got shape {arr.shape}")
        if arr.dtype != np.uint8:
            if arr.dtype.kind not in "iu":
                raise TypeError(f"codes must be integers, got dtype {arr.dtype}")
            if arr.size and (arr.min() < 0 or arr.max() > 3):
                raise ValueError("codes must be in 0..3")
            arr = arr.astype(np.uint8)
        n, trs = self._sm.step_block(arr, _us(t0_s, "t0_s"), _us(dt_s, "dt_s"))
        return int(n), [_convert(t) for t in trs]

    def run(self, codes: Any, t0_s: float, dt_s: float) -> list[Transition]:
        """Step a whole block and return every transition in it (no actions answered in between)."""
        arr = np.ascontiguousarray(codes)
        out: list[Transition] = []
        i = 0
        t0_us, dt_us = _us(t0_s, "t0_s"), _us(dt_s, "dt_s")
        while i < arr.size:
            n, trs = self._sm.step_block(arr[i:].astype(np.uint8, copy=False), t0_us + i * dt_us, dt_us)
            out.extend(_convert(t) for t in trs)
            i += n
        return out

    def tick(self, t_s: float) -> list[Transition]:
        return [_convert(t) for t in self._sm.tick(_us(t_s))]

    def estimate_done(self, decision: Any, t_s: float) -> list[Transition]:
        """Hand in the decision asked for by START_ESTIMATE: any object with ``grasp`` (Grasp, str or
        None), ``n_valid``, ``n_frames``, ``short_m``, ``long_m`` (e.g. ``Vision.estimate()``'s)."""
        g = getattr(decision, "grasp", None)
        if g is None:
            gi = 9
        elif isinstance(g, Grasp):
            gi = g.index
        else:
            gi = Grasp.parse(str(g)).index
        return [_convert(t) for t in self._sm.estimate_done(
            gi, int(decision.n_valid), int(getattr(decision, "n_frames", decision.n_valid)),
            float(getattr(decision, "short_m", 0.0)), float(getattr(decision, "long_m", 0.0)), _us(t_s))]

    def reset(self, t_s: float) -> list[Transition]:
        return [_convert(t) for t in self._sm.reset(_us(t_s))]


def transition_table() -> list[tuple[str, str, str, str, str]]:
    """The core's transition table: (from, event, to, action, ignored-because); '*' any, '=' same."""
    from .. import _core

    return [tuple(r) for r in _core.transition_table()]


def format_table(rows: Iterable[tuple[str, ...]] | None = None) -> str:
    rows = list(rows if rows is not None else transition_table())
    head = ("from", "event", "to", "action", "note")
    w = [max(len(r[i]) for r in rows + [head]) for i in range(5)]
    lines = ["  ".join(h.ljust(w[i]) for i, h in enumerate(head))]
    lines += ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in rows]
    return "\n".join(lines)
