"""Simulated users: two-channel surface EMG with bursts, noise, crosstalk and fatigue.

A :class:`SubjectProfile` holds one subject's muscles and habits (amplitudes, rest noise,
crosstalk between the channels, how fast they fatigue and recover, how strong and long their
commands are, how quickly they react). :class:`VirtualEmg` is an :class:`EmgSource` that plays the
contractions scheduled on it::

    user = VirtualEmg(profile, seed=1)
    user.contract("extensor", t_s=2.0)        # a command burst at 2 s
    t0, block = user.read(20)                 # (20, 2) samples, columns flexor, extensor

The model, per channel c and sample t:
``x_c = dc + hum + rest_noise + F_c a_c(t) g_c w_c(t) + k F_o a_o(t) g_o w_o(t)``
with a_c the activation envelope (raised-cosine on/off ramps), g_c the gain at full effort, w white
Gaussian noise (the interference pattern), k the crosstalk from the other muscle o, and F_c a
fatigue factor that falls while the muscle works and recovers at rest.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from .base import EmgSource

__all__ = ["SubjectProfile", "VirtualEmg", "virtual_subjects", "CHANNELS", "simulate_calibration"]

CHANNELS = {"flexor": 0, "extensor": 1}


@dataclass(frozen=True)
class SubjectProfile:
    name: str = "S01"
    flexor_gain_v: float = 0.8        # EMG std at maximal contraction [V at the DAQ]
    extensor_gain_v: float = 0.6
    noise_v: float = 0.01             # rest noise std
    crosstalk: float = 0.10           # fraction of the other muscle seen on each channel
    dc_offset_v: float = 0.05         # amplifier offset (removed by the high-pass)
    hum_v: float = 0.003              # 50 Hz mains interference amplitude
    effort: float = 0.35              # typical command strength (fraction of maximal)
    effort_sd: float = 0.05
    burst_s: float = 0.45             # typical command duration
    ramp_s: float = 0.03              # on/off ramp of a contraction
    reaction_s: float = 0.35          # from a cue to the start of a contraction
    reaction_sd_s: float = 0.08
    aim_s: tuple[float, float] = (2.0, 3.0)   # aiming time (the paper: 2-3 s)
    reach_s: float = 1.2              # from preshape to hand around the object
    transport_s: float = 2.0          # from grasp to the place location
    fatigue_per_s: float = 0.02       # amplitude lost per second of full contraction
    recovery_s: float = 20.0          # recovery time constant at rest
    aim_skill: float = 0.9            # probability of aiming well (laser on the object)

    def gain(self, channel: int) -> float:
        return self.flexor_gain_v if channel == 0 else self.extensor_gain_v


def virtual_subjects(n: int = 13, seed: int = 2010) -> list[SubjectProfile]:
    """``n`` subjects with varied amplitudes, noise, crosstalk, fatigue, speed and aim (seeded)."""
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        out.append(SubjectProfile(
            name=f"S{i + 1:02d}",
            flexor_gain_v=float(rng.uniform(0.4, 1.2)),
            extensor_gain_v=float(rng.uniform(0.3, 1.0)),
            noise_v=float(rng.uniform(0.005, 0.02)),
            crosstalk=float(rng.uniform(0.03, 0.2)),
            dc_offset_v=float(rng.uniform(-0.1, 0.1)),
            effort=float(rng.uniform(0.25, 0.5)),
            burst_s=float(rng.uniform(0.3, 0.7)),
            reaction_s=float(rng.uniform(0.25, 0.5)),
            aim_s=(float(rng.uniform(1.8, 2.4)), float(rng.uniform(2.6, 3.2))),
            reach_s=float(rng.uniform(0.8, 1.8)),
            transport_s=float(rng.uniform(1.5, 3.0)),
            fatigue_per_s=float(rng.uniform(0.005, 0.04)),
            aim_skill=float(rng.uniform(0.85, 0.98)),
        ))
    return out


@dataclass
class _Burst:
    channel: int
    t0: float
    t1: float
    effort: float


class VirtualEmg(EmgSource):
    """An :class:`EmgSource` playing a virtual user's scheduled contractions on a sample clock."""

    def __init__(self, profile: SubjectProfile, *, sample_rate_hz: float = 2000.0, seed: int = 0,
                 t0_s: float = 0.0):
        self.profile = profile
        self.sample_rate_hz = float(sample_rate_hz)
        self._rng = np.random.default_rng(seed)
        self._n = 0
        self._t0 = t0_s
        self._bursts: list[_Burst] = []
        self._fatigue = np.ones(2)
        self.onsets: list[tuple[int, float]] = []   # (channel, t) of every contraction started

    @property
    def t_s(self) -> float:
        """Time of the next sample."""
        return self._t0 + self._n / self.sample_rate_hz

    def contract(self, muscle: str | int, t_s: Optional[float] = None, duration_s: Optional[float] = None,
                 effort: Optional[float] = None) -> tuple[float, float]:
        """Schedule a contraction; defaults: now, the subject's burst length and effort (with its
        trial-to-trial spread). Returns (start, end)."""
        ch = CHANNELS[muscle] if isinstance(muscle, str) else int(muscle)
        if ch not in (0, 1):
            raise ValueError(f"muscle must be 'flexor', 'extensor', 0 or 1, got {muscle!r}")
        p = self.profile
        t0 = self.t_s if t_s is None else float(t_s)
        d = p.burst_s * float(self._rng.uniform(0.8, 1.2)) if duration_s is None else float(duration_s)
        e = (max(0.05, float(self._rng.normal(p.effort, p.effort_sd))) if effort is None else float(effort))
        if d <= 0 or not 0 < e <= 1.5:
            raise ValueError(f"duration must be positive and effort in (0, 1.5], got {d}, {e}")
        self._bursts.append(_Burst(ch, t0, t0 + d, e))
        self.onsets.append((ch, t0))
        return t0, t0 + d

    def co_contract(self, t_s: Optional[float] = None, duration_s: Optional[float] = None) -> None:
        t0 = self.t_s if t_s is None else t_s
        self.contract(0, t0, duration_s)
        self.contract(1, t0, duration_s)

    def _envelope(self, t: np.ndarray, ch: int) -> np.ndarray:
        p = self.profile
        a = np.zeros_like(t)
        r = max(p.ramp_s, 1e-6)
        for b in self._bursts:
            if b.channel != ch or b.t1 + r < t[0] or b.t0 > t[-1]:
                continue
            up = np.clip((t - b.t0) / r, 0.0, 1.0)
            down = np.clip((b.t1 + r - t) / r, 0.0, 1.0)
            env = 0.5 - 0.5 * np.cos(np.pi * np.minimum(up, down))
            a = np.maximum(a, b.effort * env)
        return a

    def read(self, n: int) -> tuple[float, np.ndarray]:
        if n <= 0:
            raise ValueError(f"n must be positive, got {n}")
        t_first = self.t_s
        chunk = max(1, int(self.sample_rate_hz * 0.02))  # fatigue evolves every 20 ms
        x = np.empty((n, 2))
        for i in range(0, n, chunk):
            x[i:i + chunk] = self._read_chunk(min(chunk, n - i))
        r = self.profile.ramp_s
        self._bursts = [b for b in self._bursts if b.t1 + r >= self.t_s]  # forget finished bursts
        return t_first, x

    def _read_chunk(self, n: int) -> np.ndarray:
        p = self.profile
        fs = self.sample_rate_hz
        t = self.t_s + np.arange(n) / fs
        act = np.stack([self._envelope(t, 0), self._envelope(t, 1)])         # (2, n)
        amp = act * self._fatigue[:, None] * np.array([p.flexor_gain_v, p.extensor_gain_v])[:, None]
        muscle = amp * self._rng.standard_normal((2, n))
        x = np.empty((n, 2))
        x[:, 0] = muscle[0] + p.crosstalk * muscle[1]
        x[:, 1] = muscle[1] + p.crosstalk * muscle[0]
        x += p.noise_v * self._rng.standard_normal((n, 2))
        x += p.dc_offset_v + p.hum_v * np.sin(2 * np.pi * 50.0 * t)[:, None]
        # fatigue falls with work and recovers towards 1 at rest
        dt = n / fs
        work = act.mean(axis=1)
        self._fatigue += dt * (-p.fatigue_per_s * work * self._fatigue + (1.0 - self._fatigue) / p.recovery_s)
        np.clip(self._fatigue, 0.05, 1.0, out=self._fatigue)
        self._n += n
        return x

    @property
    def fatigue(self) -> tuple[float, float]:
        return float(self._fatigue[0]), float(self._fatigue[1])


def simulate_calibration(profile: SubjectProfile, seed: int = 0, sample_rate_hz: float = 2000.0,
                         rest_s: float = 5.0, mvc_s: float = 3.0) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The calibration protocol on a virtual user: rest, then a maximal contraction of each muscle.
    Returns {"flexor": (rest, mvc), "extensor": (rest, mvc)} single-channel recordings."""
    src = VirtualEmg(replace(profile, fatigue_per_s=0.0), sample_rate_hz=sample_rate_hz, seed=seed)
    n_rest, n_mvc = int(rest_s * sample_rate_hz), int(mvc_s * sample_rate_hz)
    _, rest = src.read(n_rest)
    out = {}
    for name, ch in CHANNELS.items():
        src.contract(ch, src.t_s + 0.2, mvc_s - 0.4, effort=1.0)
        _, mvc = src.read(n_mvc)
        out[name] = (rest[:, ch].copy(), mvc[:, ch].copy())
    return out


