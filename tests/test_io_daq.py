"""The nidaqmx backend, tested against nidaqmx's own interface: the interpreter that nidaqmx's
Task talks to is replaced by an autospec of ``nidaqmx._base_interpreter.BaseInterpreter`` (as
nidaqmx's own unit tests do), so every call goes through nidaqmx's real Task, channel, timing and
stream-reader code, and is checked against the real interpreter signatures."""
from __future__ import annotations

from unittest import mock

import numpy as np
import pytest

nidaqmx = pytest.importorskip("nidaqmx")
from nidaqmx._base_interpreter import BaseInterpreter  # noqa: E402
from nidaqmx.constants import (AcquisitionType, Edge, FillMode, Level,  # noqa: E402
                               TerminalConfiguration, TimeUnits, VoltageUnits)

from cvs_embedded.io.daq import (DaqUnavailableError, NidaqEmg, NidaqUltrasound,  # noqa: E402
                                 check_daq)


@pytest.fixture
def interpreter():
    interp = mock.create_autospec(BaseInterpreter, instance=True)
    handles = iter(f"task{i}" for i in range(100))
    interp.create_task.side_effect = lambda name: (next(handles), True)
    interp.get_task_attribute_string.return_value = "cvs"
    with mock.patch("nidaqmx.utils._select_interpreter", autospec=True) as select:
        select.return_value = interp
        yield interp


def test_without_the_driver_the_error_says_what_to_install():
    # the real nidaqmx on a machine without NI-DAQmx
    with pytest.raises(DaqUnavailableError, match="NI-DAQmx driver not found.*install NI-DAQmx"):
        NidaqEmg("Dev1").open()
    with pytest.raises(DaqUnavailableError, match="Dev1"):
        NidaqUltrasound("Dev1").open()
    report = check_daq("Dev1")
    assert [ok for _, ok, _ in report] == [False, False]
    assert all("driver not found" in d for _, _, d in report)


def test_emg_task_setup_two_channels_continuous_2khz(interpreter):
    src = NidaqEmg("Dev3", ("ai2", "ai5"), sample_rate_hz=2000.0, buffer_s=1.0, clock=lambda: 100.0)
    src.open()
    interpreter.create_task.assert_called_once_with("cvs-emg")
    calls = interpreter.create_ai_voltage_chan.call_args_list
    assert [c.args[1] for c in calls] == ["Dev3/ai2", "Dev3/ai5"]
    for c in calls:
        assert c.args[3] == TerminalConfiguration.DIFF.value
        assert (c.args[4], c.args[5]) == (-10.0, 10.0)
        assert c.args[6] == VoltageUnits.VOLTS.value
    interpreter.cfg_samp_clk_timing.assert_called_once_with(
        "task0", 2000.0, "", Edge.RISING.value, AcquisitionType.CONTINUOUS.value, 2000)
    interpreter.start_task.assert_called_once_with("task0")
    src.close()
    interpreter.clear_task.assert_called_once_with("task0")


def test_emg_reads_blocks_into_a_preallocated_buffer(interpreter):
    counter = {"n": 0}

    def fill(task, n, timeout, fill_mode, data):
        assert fill_mode == FillMode.GROUP_BY_CHANNEL.value
        assert data.shape == (2, n) and data.dtype == np.float64
        base = counter["n"]
        data[0, :] = base + np.arange(n)          # flexor
        data[1, :] = -(base + np.arange(n))       # extensor
        counter["n"] += n
        return data, n

    interpreter.read_analog_f64.side_effect = fill
    interpreter.get_read_attribute_uint32.return_value = 2  # two channels to read
    with NidaqEmg("Dev1", clock=lambda: 10.0) as src:
        t0, a = src.read(20)
        buf_id = id(src._buf)
        t1, b = src.read(20)
        assert id(src._buf) == buf_id  # no allocation per block
    assert a.shape == (20, 2)
    assert (t0, t1) == (10.0, 10.0 + 20 / 2000.0)
    np.testing.assert_array_equal(b[:, 0], np.arange(20, 40))
    np.testing.assert_array_equal(b[:, 1], -np.arange(20, 40))
    assert interpreter.read_analog_f64.call_args.args[1] == 20
    assert interpreter.read_analog_f64.call_args.args[2] == 1.0


def test_emg_driver_errors_become_clear_messages(interpreter):
    interpreter.cfg_samp_clk_timing.side_effect = nidaqmx.errors.DaqError("rate too high", -200077)
    with pytest.raises(DaqUnavailableError, match="Dev1.*sample clock failed.*rate too high"):
        NidaqEmg("Dev1").open()
    interpreter.clear_task.assert_called_once()  # the half-opened task is released
    with pytest.raises(ValueError, match="two inputs"):
        NidaqEmg("Dev1", ("ai0",))
    with pytest.raises(ValueError, match="terminal must be one of"):
        NidaqEmg("Dev1", terminal="BOGUS").open()


class FakeClock:
    def __init__(self):
        self.t = 0.0
        self.sleeps: list[float] = []

    def __call__(self) -> float:
        return self.t

    def sleep(self, s: float) -> None:
        self.sleeps.append(s)
        self.t += s


def test_ultrasound_counter_setup_and_distance(interpreter):
    clk = FakeClock()
    echoes = iter([1160e-6, 0.036])  # 20 cm, then no target
    interpreter.read_counter_scalar_f64.side_effect = lambda task, timeout: next(echoes)
    us = NidaqUltrasound("Dev2", "ctr0", "ctr1", clock=clk, sleep=clk.sleep).open()
    co = interpreter.create_co_pulse_chan_time.call_args
    assert co.args[1] == "Dev2/ctr0"
    assert co.args[3] == TimeUnits.SECONDS.value
    assert co.args[4] == Level.LOW.value
    assert co.args[7] == pytest.approx(10e-6)  # high time: the 10 us trigger
    ci = interpreter.create_ci_pulse_width_chan.call_args
    assert ci.args[1] == "Dev2/ctr1"
    assert ci.args[5] == TimeUnits.SECONDS.value
    assert ci.args[6] == Edge.RISING.value
    p = us.read()
    assert p.distance_m == pytest.approx(0.20)
    assert p.echo_s == pytest.approx(1160e-6)
    # the echo counter is armed before the trigger fires
    names = [c[0] for c in interpreter.method_calls if c[0] in ("start_task", "stop_task")]
    assert names[:2] == ["start_task", "start_task"]
    assert interpreter.start_task.call_args_list[0].args[0] == "task1"  # echo (ci) task first
    assert interpreter.start_task.call_args_list[1].args[0] == "task0"
    clk.t += 0.01
    q = us.read()
    assert q.distance_m is None  # ~36 ms echo: no target
    assert clk.sleeps == [pytest.approx(0.04)]  # at most one ping per 50 ms
    assert q.t_s == pytest.approx(0.05)
    us.close()
    assert interpreter.clear_task.call_count == 2


def test_ultrasound_rejects_fast_ping_rates():
    with pytest.raises(ValueError, match="50 ms"):
        NidaqUltrasound(min_period_s=0.01)
