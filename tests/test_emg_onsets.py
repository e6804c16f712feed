"""Onset detection on EMG from independent generators: NeuroKit2's ``emg_simulate`` (its burst
layout gives exact true onsets) and the project's virtual users."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("cvs_embedded._core")

from cvs_embedded.control.emg import calibrate_channel, calibrated_params  # noqa: E402
from cvs_embedded.control.onset import score_onsets  # noqa: E402
from cvs_embedded.control.params import EmgParams  # noqa: E402
from cvs_embedded.io.virtual_user import VirtualEmg, simulate_calibration, virtual_subjects  # noqa: E402

FS = 2000


def nk_channel(seed: int, duration_s: int = 30, bursts: int = 6, burst_s: float = 1.0, noise: float = 0.01):
    """One channel from NeuroKit2 and its true onsets [s]. emg_simulate builds the signal at 1 kHz as
    quiet, burst, quiet, ..., quiet (equal quiet periods) and resamples it to the requested rate."""
    nk = pytest.importorskip("neurokit2")
    x = nk.emg_simulate(duration=duration_s, sampling_rate=FS, burst_number=bursts, burst_duration=burst_s,
                        noise=noise, random_state=seed)
    n_quiet = int(1000 * (duration_s - bursts * burst_s) / (bursts + 1))
    n_burst = int(1000 * burst_s)
    onsets = [(k * (n_quiet + n_burst) + n_quiet) / 1000.0 for k in range(bursts)]
    return np.asarray(x, dtype=np.float64), onsets


def test_neurokit_bursts_detected_within_the_window_with_no_false_triggers():
    flex, on_f = nk_channel(seed=11)
    ext, on_e = nk_channel(seed=12, bursts=5)
    x = np.column_stack([flex, ext])
    assert abs(x.mean()) > 0.05  # NeuroKit's output carries a DC offset ...
    p = EmgParams(flexor_on=0.15, flexor_off=0.10, extensor_on=0.15, extensor_off=0.10)  # 10 Hz high-pass on
    scores = score_onsets(x, [on_f, on_e], p)
    for s, n in zip(scores, (6, 5)):
        assert s.n_true == n and s.n_detected == n and s.false_triggers == 0
        # MAV of a uniform(-1, 1) burst is 0.5: it crosses 0.15 after 30 % of the 100 ms window,
        # then 10 ms debounce
        assert 0.025 <= s.median_delay_s <= 0.06
        assert s.max_delay_s <= 0.08
    # ... which, left in, adds to every MAV (|0.08 + x|) and biases the detector early
    raw = score_onsets(x, [on_f, on_e], EmgParams(highpass_hz=0.0, flexor_on=0.15, flexor_off=0.10,
                                                  extensor_on=0.15, extensor_off=0.10))
    assert raw[0].median_delay_s < scores[0].median_delay_s


def test_neurokit_at_higher_noise_false_trigger_rate_is_reported():
    flex, on_f = nk_channel(seed=21, noise=0.3)
    ext, on_e = nk_channel(seed=22, noise=0.3)
    x = np.column_stack([flex, ext])
    tight = score_onsets(x, [on_f, on_e], EmgParams(flexor_on=0.2, flexor_off=0.15, extensor_on=0.2,
                                                    extensor_off=0.15))
    # gaussian noise of 0.3 has MAV 0.24 > the 0.2 level: the channel is permanently "on"
    # and nothing is detected at the onsets -- the calibration must see this
    assert sum(s.n_detected for s in tight) < 12
    good = score_onsets(x, [on_f, on_e], EmgParams(flexor_on=0.40, flexor_off=0.32, extensor_on=0.40,
                                                   extensor_off=0.32))
    assert all(s.n_detected == 6 and s.false_per_min == 0 for s in good)


def test_virtual_users_calibrated_thresholds_detect_commands_and_resist_crosstalk():
    for i, prof in enumerate(virtual_subjects(4, seed=3)):
        cal = simulate_calibration(prof, seed=i)
        p = calibrated_params(EmgParams(), calibrate_channel(*cal["flexor"]), calibrate_channel(*cal["extensor"]))
        user = VirtualEmg(prof, seed=100 + i)
        onsets: list[list[float]] = [[], []]
        t = 1.0
        for k in range(12):
            ch = k % 2
            user.contract(ch, t)
            onsets[ch].append(t)
            t += 2.5
        _, x = user.read(int((t + 1) * FS))
        s_f, s_e = score_onsets(x, onsets, p, max_delay_s=0.3)
        for s in (s_f, s_e):
            assert s.n_detected == s.n_true == 6, prof
            assert s.false_triggers == 0, prof  # crosstalk from the other muscle never triggers
            assert s.median_delay_s < 0.2
