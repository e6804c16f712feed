"""Configuration sections ``[emg]`` and ``[control]`` (pure Python: no compiled extension needed)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..config import ConfigError, _num, register_section

__all__ = ["EmgParams", "ControlParams", "MODES"]

MAX_WINDOW_SAMPLES = 1024  # cvs::kMavMaxWindow
MODES = ("rolling", "paper")


@dataclass(frozen=True)
class EmgParams:
    """The paper's myoelectric interface: 2 kHz, MAV over 100 ms, one threshold pair per channel.

    Levels are MAV values in the input's units (volts at the DAQ). ``on`` starts the bit after it
    has been exceeded for ``min_on_ms``; ``off`` (<= ``on``: the hysteresis band) stops it after
    ``min_off_ms`` below.
    """

    sample_rate_hz: float = field(default=2000.0, metadata=_num(100.0, 20000.0))
    window_samples: int = field(default=200, metadata=_num(1, MAX_WINDOW_SAMPLES))
    hop_samples: int = field(default=1, metadata=_num(1, MAX_WINDOW_SAMPLES))
    full_scale_v: float = field(default=10.0, metadata=_num(0.0, 100.0, lo_open=True))
    highpass_hz: float = field(default=10.0, metadata=_num(0.0, 1000.0))
    flexor_on: float = field(default=0.10, metadata=_num(0.0, 100.0, lo_open=True))
    flexor_off: float = field(default=0.07, metadata=_num(0.0, 100.0, lo_open=True))
    extensor_on: float = field(default=0.10, metadata=_num(0.0, 100.0, lo_open=True))
    extensor_off: float = field(default=0.07, metadata=_num(0.0, 100.0, lo_open=True))
    min_on_ms: float = field(default=10.0, metadata=_num(0.0, 5000.0))
    min_off_ms: float = field(default=50.0, metadata=_num(0.0, 5000.0))
    block_samples: int = field(default=20, metadata=_num(1, 100000))

    def check(self, prefix: str) -> None:
        if self.hop_samples > self.window_samples:
            raise ConfigError(f"{prefix}.hop_samples",
                              f"{self.hop_samples} exceeds window_samples = {self.window_samples}")
        for ch in ("flexor", "extensor"):
            on, off = getattr(self, f"{ch}_on"), getattr(self, f"{ch}_off")
            if off > on:
                raise ConfigError(f"{prefix}.{ch}_off",
                                  f"{off} is above {ch}_on = {on}; the off level must not exceed the on level")
        if self.highpass_hz >= self.sample_rate_hz / 2:
            raise ConfigError(f"{prefix}.highpass_hz",
                              f"{self.highpass_hz} Hz is not below the Nyquist frequency {self.sample_rate_hz / 2} Hz")

    # derived values in samples, as the core takes them
    def ms_to_samples(self, ms: float) -> int:
        return int(round(ms * 1e-3 * self.sample_rate_hz))

    @property
    def min_on_samples(self) -> int:
        return self.ms_to_samples(self.min_on_ms)

    @property
    def min_off_samples(self) -> int:
        return self.ms_to_samples(self.min_off_ms)

    @property
    def dc_alpha(self) -> float:
        """Pole of the DC blocker (0 = off)."""
        if self.highpass_hz <= 0:
            return 0.0
        return math.exp(-2.0 * math.pi * self.highpass_hz / self.sample_rate_hz)

    @property
    def window_s(self) -> float:
        return self.window_samples / self.sample_rate_hz


@dataclass(frozen=True)
class ControlParams:
    """The state machine's timers and the controller's estimation mode."""

    mode: str = field(default="rolling", metadata={"choices": MODES})
    paper_frames: int = field(default=10, metadata=_num(1, 256))
    paper_frame_period_s: float = field(default=0.3, metadata=_num(0.0, 10.0))
    rolling_frames: int = field(default=10, metadata=_num(1, 256))
    rolling_max_age_s: float = field(default=1.0, metadata=_num(0.0, 60.0, lo_open=True))
    release_delay_s: float = field(default=3.0, metadata=_num(0.0, 3600.0, lo_open=True))
    grasp_settle_s: float = field(default=1.0, metadata=_num(0.0, 3600.0, lo_open=True))
    estimate_timeout_s: float = field(default=6.0, metadata=_num(0.0, 3600.0, lo_open=True))
    cocontraction_guard_ms: float = field(default=0.0, metadata=_num(0.0, 10000.0))
    frame_rate_hz: float = field(default=30.0, metadata=_num(0.0, 1000.0, lo_open=True))
    ultrasound_period_s: float = field(default=0.05, metadata=_num(0.05, 10.0))

    def check(self, prefix: str) -> None:
        if self.mode == "paper" and self.paper_frames * self.paper_frame_period_s >= self.estimate_timeout_s:
            raise ConfigError(f"{prefix}.estimate_timeout_s",
                              f"{self.estimate_timeout_s} s is too short for {self.paper_frames} frames at "
                              f"{self.paper_frame_period_s} s each")


register_section("emg", EmgParams)
register_section("control", ControlParams)
