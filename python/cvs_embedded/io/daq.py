"""National Instruments DAQ backend (optional extra ``cvs-embedded[daq]``: ``pip install nidaqmx``).

The paper's setup on an NI card:

* **EMG**: two analogue inputs (flexor, extensor), 2 kHz, continuous acquisition, read in blocks
  into a preallocated buffer (no allocation per block).
* **SRF04 ultrasound**: one counter generates the 10 us trigger pulse, a second counter measures
  the echo pulse width; distance = echo [us] / 58 cm, an echo of ~36 ms means no target, and the
  sensor is pinged at most once per 50 ms.

``import nidaqmx`` works without NI's driver; opening a task then raises ``DaqNotFoundError``,
which is turned here into a :class:`DaqUnavailableError` that says what to install.
"""
from __future__ import annotations

import time
from typing import Callable, Optional, Sequence

import numpy as np

from .base import DistanceSource, EmgSource, Ping, SourceError, echo_to_distance_m

__all__ = ["DaqUnavailableError", "NidaqEmg", "NidaqUltrasound", "check_daq"]

DRIVER_HINT = ("install NI-DAQmx (the driver, from ni.com) on this machine, or run without --daq "
               "to use the simulated sources")


class DaqUnavailableError(SourceError):
    """nidaqmx is not installed, NI's driver is missing, or the device does not answer."""


def _nidaqmx():
    try:
        import nidaqmx  # noqa: F401
        import nidaqmx.constants  # noqa: F401
        import nidaqmx.errors  # noqa: F401
        import nidaqmx.stream_readers  # noqa: F401
    except ImportError as exc:
        raise DaqUnavailableError(
            f"the DAQ backend needs the nidaqmx package ({exc}); install it with "
            "`pip install cvs-embedded[daq]` (or `pip install nidaqmx`)") from None
    return nidaqmx


def _open_task(nidaqmx, name: str, device: str):
    try:
        return nidaqmx.Task(name)
    except nidaqmx.errors.DaqNotFoundError:
        raise DaqUnavailableError(f"cannot open DAQ device {device!r}: NI-DAQmx driver not found; "
                                  f"{DRIVER_HINT}") from None
    except nidaqmx.errors.DaqError as exc:
        raise DaqUnavailableError(f"cannot open DAQ device {device!r}: {exc}") from None


def _daq_call(device: str, what: str, fn, *args, **kwargs):
    import nidaqmx.errors

    try:
        return fn(*args, **kwargs)
    except nidaqmx.errors.DaqNotFoundError:
        raise DaqUnavailableError(f"DAQ device {device!r}: NI-DAQmx driver not found; {DRIVER_HINT}") from None
    except nidaqmx.errors.DaqError as exc:
        raise DaqUnavailableError(f"DAQ device {device!r}: {what} failed: {exc}") from None


class NidaqEmg(EmgSource):
    """Two analogue inputs, continuous at ``sample_rate_hz``, read in blocks of ``block_samples``."""

    def __init__(self, device: str = "Dev1", channels: Sequence[str] = ("ai0", "ai1"), *,
                 sample_rate_hz: float = 2000.0, min_v: float = -10.0, max_v: float = 10.0,
                 terminal: str = "DIFF", buffer_s: float = 2.0, timeout_s: float = 1.0,
                 clock: Callable[[], float] = time.monotonic):
        if len(channels) != 2:
            raise ValueError(f"channels must name two inputs (flexor, extensor), got {list(channels)}")
        if not 100.0 <= sample_rate_hz <= 1e6:
            raise ValueError(f"sample_rate_hz must be in [100, 1e6], got {sample_rate_hz}")
        if not min_v < max_v:
            raise ValueError(f"min_v ({min_v}) must be below max_v ({max_v})")
        self.device = device
        self.channels = tuple(channels)
        self.sample_rate_hz = float(sample_rate_hz)
        self.min_v, self.max_v = float(min_v), float(max_v)
        self.terminal = terminal
        self.buffer_samples = max(int(buffer_s * sample_rate_hz), 2)
        self.timeout_s = timeout_s
        self._clock = clock
        self._task = None
        self._reader = None
        self._buf: Optional[np.ndarray] = None
        self._n_read = 0
        self._t0: Optional[float] = None

    def open(self) -> "NidaqEmg":
        if self._task is not None:
            return self
        nidaqmx = _nidaqmx()
        from nidaqmx.constants import AcquisitionType, TerminalConfiguration

        try:
            term = TerminalConfiguration[self.terminal]
        except KeyError:
            raise ValueError(f"terminal must be one of {[t.name for t in TerminalConfiguration]}, "
                             f"got {self.terminal!r}") from None
        task = _open_task(nidaqmx, "cvs-emg", self.device)
        try:
            for ch in self.channels:
                _daq_call(self.device, f"adding {ch}", task.ai_channels.add_ai_voltage_chan,
                          f"{self.device}/{ch}", terminal_config=term, min_val=self.min_v, max_val=self.max_v)
            _daq_call(self.device, "sample clock", task.timing.cfg_samp_clk_timing, self.sample_rate_hz,
                      sample_mode=AcquisitionType.CONTINUOUS, samps_per_chan=self.buffer_samples)
            self._reader = nidaqmx.stream_readers.AnalogMultiChannelReader(task.in_stream)
            _daq_call(self.device, "start", task.start)
        except BaseException:
            task.close()
            raise
        self._task = task
        self._n_read = 0
        self._t0 = self._clock()
        return self

    def read(self, n: int) -> tuple[float, np.ndarray]:
        if self._task is None:
            raise SourceError("NidaqEmg.read() before open()")
        if n <= 0:
            raise ValueError(f"n must be positive, got {n}")
        if self._buf is None or self._buf.shape[1] != n:
            self._buf = np.empty((2, n), dtype=np.float64)  # channel-major, as DAQmx groups by channel
        _daq_call(self.device, "read", self._reader.read_many_sample, self._buf,
                  number_of_samples_per_channel=n, timeout=self.timeout_s)
        t_first = self._t0 + self._n_read / self.sample_rate_hz
        self._n_read += n
        return t_first, self._buf.T  # (n, 2) view, no copy; the decoder honours strides

    def close(self) -> None:
        if self._task is not None:
            try:
                self._task.close()
            finally:
                self._task = None
                self._reader = None


class NidaqUltrasound(DistanceSource):
    """SRF04 on two counters: ``trigger_ctr`` emits the 10 us pulse, ``echo_ctr`` measures the echo."""

    TRIGGER_S = 10e-6

    def __init__(self, device: str = "Dev1", trigger_ctr: str = "ctr0", echo_ctr: str = "ctr1", *,
                 min_period_s: float = 0.05, timeout_s: float = 0.1,
                 clock: Callable[[], float] = time.monotonic, sleep: Callable[[float], None] = time.sleep):
        if min_period_s < 0.05:
            raise ValueError(f"min_period_s must be at least 0.05 (SRF04: one ping per 50 ms), got {min_period_s}")
        self.device = device
        self.trigger_ctr = trigger_ctr
        self.echo_ctr = echo_ctr
        self.min_period_s = min_period_s
        self.timeout_s = timeout_s
        self._clock = clock
        self._sleep = sleep
        self._co = None
        self._ci = None
        self._ci_reader = None
        self._last_ping: Optional[float] = None

    def open(self) -> "NidaqUltrasound":
        if self._co is not None:
            return self
        nidaqmx = _nidaqmx()
        from nidaqmx.constants import Edge, Level, TimeUnits

        co = _open_task(nidaqmx, "cvs-srf04-trigger", self.device)
        ci = None
        try:
            _daq_call(self.device, f"trigger counter {self.trigger_ctr}", co.co_channels.add_co_pulse_chan_time,
                      f"{self.device}/{self.trigger_ctr}", units=TimeUnits.SECONDS, idle_state=Level.LOW,
                      initial_delay=0.0, low_time=self.TRIGGER_S, high_time=self.TRIGGER_S)
            ci = _open_task(nidaqmx, "cvs-srf04-echo", self.device)
            _daq_call(self.device, f"echo counter {self.echo_ctr}", ci.ci_channels.add_ci_pulse_width_chan,
                      f"{self.device}/{self.echo_ctr}", min_val=100e-6, max_val=0.040,
                      units=TimeUnits.SECONDS, starting_edge=Edge.RISING)
        except BaseException:
            co.close()
            if ci is not None:
                ci.close()
            raise
        self._co, self._ci = co, ci
        self._ci_reader = nidaqmx.stream_readers.CounterReader(ci.in_stream)
        return self

    def read(self) -> Ping:
        """One ping: wait out the minimum period, arm the echo counter, fire the trigger, read."""
        import nidaqmx.errors

        if self._co is None:
            raise SourceError("NidaqUltrasound.read() before open()")
        now = self._clock()
        if self._last_ping is not None and now - self._last_ping < self.min_period_s:
            self._sleep(self.min_period_s - (now - self._last_ping))
            now = self._clock()
        self._last_ping = now
        _daq_call(self.device, "arming the echo counter", self._ci.start)
        echo_s: Optional[float]
        try:
            _daq_call(self.device, "trigger pulse", self._co.start)
            _daq_call(self.device, "trigger pulse", self._co.wait_until_done, timeout=self.timeout_s)
            self._co.stop()
            try:
                echo_s = float(self._ci_reader.read_one_sample_double(timeout=self.timeout_s))
            except nidaqmx.errors.DaqReadError:
                echo_s = None  # no pulse within the timeout: no sensor or no echo
        finally:
            self._ci.stop()
        return Ping(t_s=now, distance_m=echo_to_distance_m(echo_s), echo_s=echo_s)

    def close(self) -> None:
        for name in ("_co", "_ci"):
            task = getattr(self, name)
            if task is not None:
                try:
                    task.close()
                finally:
                    setattr(self, name, None)


def check_daq(device: str, emg_channels: Sequence[str] = ("ai0", "ai1"), trigger_ctr: str = "ctr0",
              echo_ctr: str = "ctr1", sample_rate_hz: float = 2000.0) -> list[tuple[str, bool, str]]:
    """Open each DAQ part and report (what, ok, detail) — for ``cvs-embedded run --check``."""
    out: list[tuple[str, bool, str]] = []
    try:
        with NidaqEmg(device, emg_channels, sample_rate_hz=sample_rate_hz) as emg:
            _, block = emg.read(int(sample_rate_hz // 10))
            rms = np.sqrt(np.mean(np.square(block), axis=0))
            out.append((f"EMG {device}/{','.join(emg_channels)}", True,
                        f"100 ms read, rms flexor {rms[0]:.4f} V, extensor {rms[1]:.4f} V"))
    except (SourceError, ValueError) as exc:
        out.append((f"EMG {device}/{','.join(emg_channels)}", False, str(exc)))
    try:
        with NidaqUltrasound(device, trigger_ctr, echo_ctr) as us:
            p = us.read()
            detail = "no echo" if p.distance_m is None else f"{p.distance_m:.3f} m"
            out.append((f"SRF04 {device}/{trigger_ctr}->{echo_ctr}", True, detail))
    except (SourceError, ValueError) as exc:
        out.append((f"SRF04 {device}/{trigger_ctr}->{echo_ctr}", False, str(exc)))
    return out
