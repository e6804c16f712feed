"""The two-channel myoelectric interface: blocks of raw EMG in, 2-bit codes out.

    dec = EmgDecoder(cfg.emg)          # from the [emg] section
    codes = dec.process(block)         # block: (n, 2) float, columns flexor, extensor
    codes, mav = dec.process(block, with_mav=True)

The work happens in the C++ core (``cvs::EmgDecoder``): one call per block, no copy of the input,
the GIL released. Bit 0 of a code is the flexor, bit 1 the extensor.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Sequence

import numpy as np

from .params import EmgParams

__all__ = ["EmgDecoder", "FLEXOR", "EXTENSOR", "CODE_FLEXOR", "CODE_EXTENSOR", "ChannelCalibration",
           "calibrate_channel", "calibrated_params", "as_block"]

FLEXOR, EXTENSOR = 0, 1
CODE_FLEXOR, CODE_EXTENSOR = 1, 2
_FLOAT_DTYPES = (np.float32, np.float64)


def as_block(samples: Any, name: str = "samples") -> np.ndarray:
    """Check an EMG block: a 2-D float array of shape (n, 2). Returns it without copying when it
    already is float32/float64; integer input is converted to float64."""
    arr = np.asarray(samples)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{name} must have shape (n, 2) (columns flexor, extensor), got {arr.shape}")
    if arr.dtype.type not in _FLOAT_DTYPES:
        if arr.dtype.kind in "iu":
            arr = arr.astype(np.float64)
        else:
            raise TypeError(f"{name} must be a float32/float64 array, got dtype {arr.dtype}")
    return arr


class EmgDecoder:
    """MAV -> thresholds -> 2-bit code for two channels (``cvs::EmgDecoder``)."""

    def __init__(self, params: EmgParams | None = None):
        from .. import _core

        self.params = params or EmgParams()
        p = self.params
        self._dec = _core.EmgDecoder(
            window_samples=p.window_samples, hop_samples=p.hop_samples, full_scale=p.full_scale_v,
            flexor_on=p.flexor_on, flexor_off=p.flexor_off,
            extensor_on=p.extensor_on, extensor_off=p.extensor_off,
            min_on_samples=p.min_on_samples, min_off_samples=p.min_off_samples, dc_alpha=p.dc_alpha)

    def process(self, samples: Any, with_mav: bool = False):
        """Decode a block of samples; returns codes (uint8, one per sample) or (codes, mav)."""
        block = as_block(samples)
        codes, mav = self._dec.process(block, with_mav)
        return (codes, mav) if with_mav else codes

    def reset(self) -> None:
        self._dec.reset()

    @property
    def code(self) -> int:
        return int(self._dec.code)

    @property
    def samples(self) -> int:
        """Samples processed since construction or reset()."""
        return int(self._dec.samples)

    @property
    def mav(self) -> tuple[float, float]:
        return tuple(self._dec.mav)  # type: ignore[return-value]

    @property
    def levels(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return self._dec.levels

    def set_levels(self, channel: int, on: float, off: float) -> None:
        """Change one channel's thresholds at run time (``channel`` 0 flexor, 1 extensor)."""
        self._dec.set_levels(channel, on, off)

    @property
    def delay_s(self) -> float:
        """Delay that the window itself adds: half a window for a step, plus the debounce."""
        p = self.params
        return (p.window_samples / 2 + p.min_on_samples) / p.sample_rate_hz


# ------------------------------------------------------------------------------------------
# Calibration: rest and maximal voluntary contraction (MVC) per channel -> threshold levels.
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ChannelCalibration:
    rest_mav: float      # median MAV at rest
    rest_p99: float      # 99th percentile of the rest MAV
    mvc_mav: float       # median MAV over the strongest second of the contraction
    on: float
    off: float

    @property
    def snr(self) -> float:
        return self.mvc_mav / max(self.rest_mav, 1e-12)


def _mav_trace(x: np.ndarray, params: EmgParams) -> np.ndarray:
    """MAV of one channel through the same core decoder (both columns fed with the signal)."""
    dec = EmgDecoder(params)
    _, mav = dec.process(np.column_stack([x, x]).astype(np.float64), with_mav=True)
    return mav[params.window_samples:, 0]


def calibrate_channel(rest: Sequence[float], mvc: Sequence[float], params: EmgParams | None = None,
                      on_fraction: float = 0.15, off_fraction: float = 0.10) -> ChannelCalibration:
    """Threshold levels from a rest recording and a maximal-contraction recording of one channel.

    ``on = rest_p99 + on_fraction * (mvc - rest_p99)``, ``off`` likewise with ``off_fraction``.
    Raises ValueError when the recordings are too short or the contraction is not clearly above rest.
    """
    p = params or EmgParams()
    if not 0.0 < off_fraction <= on_fraction < 1.0:
        raise ValueError(f"need 0 < off_fraction <= on_fraction < 1, got {off_fraction}, {on_fraction}")
    rest = np.asarray(rest, dtype=np.float64).ravel()
    mvc = np.asarray(mvc, dtype=np.float64).ravel()
    need = p.window_samples + int(p.sample_rate_hz * 0.5)
    for name, x in (("rest", rest), ("mvc", mvc)):
        if x.size < need:
            raise ValueError(f"{name} recording has {x.size} samples; need at least {need} "
                             f"({need / p.sample_rate_hz:.2f} s at {p.sample_rate_hz:g} Hz)")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{name} recording contains NaN or infinite samples")
    rest_mav = _mav_trace(rest, p)
    mvc_mav = _mav_trace(mvc, p)
    r_med = float(np.median(rest_mav))
    r_p99 = float(np.percentile(rest_mav, 99))
    # the strongest second of the contraction (or all of it, if shorter)
    win = min(mvc_mav.size, int(p.sample_rate_hz))
    csum = np.concatenate([[0.0], np.cumsum(mvc_mav)])
    best = int(np.argmax(csum[win:] - csum[:-win]))
    m_med = float(np.median(mvc_mav[best:best + win]))
    if m_med < 3.0 * r_p99:
        raise ValueError(f"contraction MAV {m_med:.4g} is not clearly above rest (99th percentile "
                         f"{r_p99:.4g}); check the electrodes or contract harder")
    on = r_p99 + on_fraction * (m_med - r_p99)
    off = r_p99 + off_fraction * (m_med - r_p99)
    return ChannelCalibration(rest_mav=r_med, rest_p99=r_p99, mvc_mav=m_med, on=on, off=off)


def calibrated_params(params: EmgParams, flexor: ChannelCalibration,
                      extensor: ChannelCalibration) -> EmgParams:
    return replace(params, flexor_on=flexor.on, flexor_off=flexor.off,
                   extensor_on=extensor.on, extensor_off=extensor.off)
