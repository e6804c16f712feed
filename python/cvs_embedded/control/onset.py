"""Onset-detection scoring: detection delay and false triggers of the EMG decoder on signals with
known true onsets (used by the tests against NeuroKit2's generator and by the benchmarks)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .emg import EmgDecoder
from .params import EmgParams

__all__ = ["OnsetScore", "rising_edges", "score_onsets"]


@dataclass(frozen=True)
class OnsetScore:
    n_true: int
    n_detected: int            # true onsets followed by a rising edge within max_delay_s
    delays_s: tuple[float, ...]
    false_triggers: int        # rising edges not explained by a true onset
    minutes: float

    @property
    def median_delay_s(self) -> float:
        return float(np.median(self.delays_s)) if self.delays_s else float("nan")

    @property
    def max_delay_s(self) -> float:
        return float(np.max(self.delays_s)) if self.delays_s else float("nan")

    @property
    def false_per_min(self) -> float:
        return self.false_triggers / self.minutes if self.minutes > 0 else float("nan")

    @property
    def missed(self) -> int:
        return self.n_true - self.n_detected


def rising_edges(codes: np.ndarray, bit: int) -> np.ndarray:
    on = (np.asarray(codes) >> bit) & 1
    return np.flatnonzero(np.diff(on.astype(np.int8), prepend=0) == 1)


def score_onsets(samples: np.ndarray, onsets_s: Sequence[Sequence[float]], params: EmgParams | None = None,
                 max_delay_s: float = 0.25, early_s: float = 0.0) -> list[OnsetScore]:
    """Decode ``samples`` (n, 2) and score each channel's rising edges against its true onsets."""
    p = params or EmgParams()
    codes = EmgDecoder(p).process(samples)
    fs = p.sample_rate_hz
    minutes = samples.shape[0] / fs / 60.0
    out = []
    for ch in range(2):
        edges = rising_edges(codes, ch) / fs
        used = np.zeros(edges.size, bool)
        delays = []
        for t in sorted(onsets_s[ch]):
            cand = np.flatnonzero(~used & (edges >= t - early_s) & (edges <= t + max_delay_s))
            if cand.size:
                used[cand[0]] = True
                delays.append(float(edges[cand[0]] - t))
        out.append(OnsetScore(n_true=len(onsets_s[ch]), n_detected=len(delays), delays_s=tuple(delays),
                              false_triggers=int((~used).sum()), minutes=minutes))
    return out
