"""The small interfaces every input backend implements (hardware, simulation, replay).

Each source is a context manager; ``read()`` returns the next item and never blocks forever (a
backend that can time out raises :class:`SourceError` naming the device). Times are seconds on the
source's clock: hardware sources stamp with ``time.monotonic()``, simulated and replayed ones with
their own session clock.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["SourceError", "EmgSource", "FrameSource", "DistanceSource", "Frame", "Ping", "NO_ECHO_S",
           "US_PER_CM", "echo_to_distance_m"]


class SourceError(RuntimeError):
    """A device could not be opened or read; the message says which and what to check."""


# SRF04: echo pulse width of 58 us per cm of range; ~36 ms when nothing reflects.
US_PER_CM = 58.0
NO_ECHO_S = 0.030  # an echo longer than this is "no target" (the sensor's 36 ms timeout; 30 ms = 5.2 m)


def echo_to_distance_m(echo_s: float | None) -> Optional[float]:
    """SRF04 echo pulse width [s] -> distance [m]; None when there was no target (or no pulse)."""
    if echo_s is None or not np.isfinite(echo_s) or echo_s <= 0 or echo_s >= NO_ECHO_S:
        return None
    return echo_s * 1e6 / US_PER_CM / 100.0


@dataclass(frozen=True)
class Frame:
    t_s: float
    image: np.ndarray  # (H, W, 3) uint8 BGR


@dataclass(frozen=True)
class Ping:
    t_s: float
    distance_m: Optional[float]  # None: no echo (no target in range)
    echo_s: Optional[float] = None


class _Source(abc.ABC):
    def open(self) -> "_Source":
        return self

    def close(self) -> None:  # noqa: B027 - optional
        pass

    def __enter__(self):
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()


class EmgSource(_Source):
    """Two-channel EMG (columns flexor, extensor) at ``sample_rate_hz``, read in blocks."""

    sample_rate_hz: float = 2000.0

    @abc.abstractmethod
    def read(self, n: int) -> tuple[float, np.ndarray]:
        """The next ``n`` samples as (time of the first sample [s], array (n, 2) float)."""


class FrameSource(_Source):
    @abc.abstractmethod
    def read(self) -> Optional[Frame]:
        """The next frame, or None at the end of a file / replay."""


class DistanceSource(_Source):
    min_period_s: float = 0.05

    @abc.abstractmethod
    def read(self) -> Ping:
        """Ping and return the distance (respecting ``min_period_s`` between pings)."""
