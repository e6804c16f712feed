"""The EMG decoder through the bindings: blocks, zero-copy strides, errors, calibration."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("cvs_embedded._core")

from cvs_embedded.config import ConfigError, load_config  # noqa: E402
from cvs_embedded.control.emg import (  # noqa: E402
    CODE_EXTENSOR, CODE_FLEXOR, EmgDecoder, calibrate_channel, calibrated_params)
from cvs_embedded.control.params import EmgParams  # noqa: E402

FS = 2000


def _burst_signal(rng, n, bursts, amp=0.5, noise=0.01):
    x = noise * rng.standard_normal(n)
    for a, b in bursts:
        x[a:b] += amp * rng.standard_normal(b - a)
    return x


def _numpy_codes(x: np.ndarray, p: EmgParams) -> np.ndarray:
    """Independent reference: MAV by convolution, then the threshold rule sample by sample."""
    w = p.window_samples
    out = np.zeros(len(x), dtype=np.uint8)
    for ch, (on, off) in enumerate(((p.flexor_on, p.flexor_off), (p.extensor_on, p.extensor_off))):
        a = np.minimum(np.abs(x[:, ch]), p.full_scale_v)
        mav = np.convolve(a, np.ones(w) / w)[: len(a)]
        active, run = False, 0
        for i in range(w - 1, len(a)):
            m = mav[i]
            if not active:
                run = run + 1 if m >= on else 0
                if run >= p.min_on_samples:
                    active, run = True, 0
            else:
                run = run + 1 if m < off else 0
                if run >= p.min_off_samples:
                    active, run = False, 0
            if active:
                out[i] |= 1 << ch
    return out


def test_codes_match_an_independent_numpy_reference():
    rng = np.random.default_rng(0)
    n = 12000
    x = np.column_stack([_burst_signal(rng, n, [(2000, 4000), (7000, 7600)]),
                         _burst_signal(rng, n, [(3000, 5000), (9000, 11000)])])
    p = EmgParams(highpass_hz=0.0)
    codes = EmgDecoder(p).process(x)
    ref = _numpy_codes(x, p)
    # the core quantises |x| to full_scale/2^24; a sample exactly at a level may differ
    assert codes.dtype == np.uint8 and codes.shape == (n,)
    assert np.mean(codes != ref) < 1e-3
    assert set(np.unique(codes)) == {0, 1, 2, 3}


def test_block_size_does_not_change_the_result_and_strides_are_honoured():
    rng = np.random.default_rng(1)
    n = 8000
    x = np.column_stack([_burst_signal(rng, n, [(1000, 3000)]), _burst_signal(rng, n, [(4000, 6000)])])
    whole = EmgDecoder().process(x)
    dec = EmgDecoder()
    parts = np.concatenate([dec.process(x[i:i + 37]) for i in range(0, n, 37)])
    np.testing.assert_array_equal(whole, parts)
    # a transposed (Fortran-order) view and a float32 copy give the same codes
    xt = np.asfortranarray(x)
    assert not xt.flags.c_contiguous
    np.testing.assert_array_equal(EmgDecoder().process(xt), whole)
    wide = np.zeros((n, 5))
    wide[:, 1], wide[:, 3] = x[:, 0], x[:, 1]
    np.testing.assert_array_equal(EmgDecoder().process(wide[:, 1::2]), whole)
    c32 = EmgDecoder().process(x.astype(np.float32))
    assert np.mean(c32 != whole) < 1e-3


def test_flexor_is_bit0_extensor_bit1():
    rng = np.random.default_rng(2)
    n = 6000
    flex = np.column_stack([_burst_signal(rng, n, [(1000, 5000)]), 0.01 * rng.standard_normal(n)])
    ext = flex[:, ::-1].copy()
    assert EmgDecoder().process(flex)[4000] == CODE_FLEXOR
    assert EmgDecoder().process(ext)[4000] == CODE_EXTENSOR


def test_mav_output_and_state_properties():
    x = np.zeros((1000, 2))
    x[:, 0] = 0.3
    x[::2, 1] = -0.2
    x[1::2, 1] = 0.2
    dec = EmgDecoder(EmgParams(highpass_hz=0.0))
    codes, mav = dec.process(x, with_mav=True)
    assert mav.shape == (1000, 2) and mav.dtype == np.float32
    assert mav[500, 0] == pytest.approx(0.3, rel=1e-5)
    assert mav[500, 1] == pytest.approx(0.2, rel=1e-5)
    assert dec.samples == 1000
    assert dec.code == codes[-1] == 3
    assert dec.mav == pytest.approx((0.3, 0.2), rel=1e-5)
    dec.set_levels(0, 0.5, 0.4)
    assert dec.levels[0] == pytest.approx((0.5, 0.4))
    dec.reset()
    assert dec.samples == 0 and dec.code == 0


def test_bad_input_raises_clear_errors():
    dec = EmgDecoder()
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        dec.process(np.zeros((10, 3)))
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        dec.process(np.zeros(10))
    with pytest.raises(TypeError, match="float32/float64"):
        dec.process(np.zeros((10, 2), dtype=np.complex64))
    x = np.zeros((10, 2))
    x[7, 1] = np.nan
    with pytest.raises(ValueError, match=r"samples\[7\] is not finite"):
        dec.process(x)
    with pytest.raises(ValueError, match="off <= on"):
        dec.set_levels(1, 0.1, 0.2)
    with pytest.raises(ValueError, match="channel must be 0"):
        dec.set_levels(2, 0.2, 0.1)
    # integers (raw ADC counts) are accepted
    assert EmgDecoder().process(np.zeros((10, 2), dtype=np.int16)).shape == (10,)
    # empty block
    assert EmgDecoder().process(np.zeros((0, 2))).shape == (0,)


def test_config_section_validation():
    cfg = load_config()
    assert cfg.emg.window_samples == 200 and cfg.emg.sample_rate_hz == 2000.0
    assert cfg.emg.min_on_samples == 20
    with pytest.raises(ConfigError, match="emg.extensor_off"):
        load_config({"emg": {"extensor_off": 0.2}})
    with pytest.raises(ConfigError, match="emg.hop_samples"):
        load_config({"emg": {"window_samples": 10, "hop_samples": 20}})
    with pytest.raises(ConfigError, match="emg.window_samples"):
        load_config({"emg": {"window_samples": 5000}})
    with pytest.raises(ConfigError, match="emg.highpass_hz"):
        load_config({"emg": {"highpass_hz": 1000.0}})
    with pytest.raises(ConfigError, match="emg.bogus"):
        load_config({"emg": {"bogus": 1}})
    with pytest.raises(ConfigError, match="control.mode"):
        load_config({"control": {"mode": "fast"}})
    with pytest.raises(ConfigError, match="control.estimate_timeout_s"):
        load_config({"control": {"mode": "paper", "estimate_timeout_s": 2.0}})


def test_dc_offset_is_removed_by_the_highpass():
    rng = np.random.default_rng(3)
    x = 0.8 + 0.01 * rng.standard_normal((6000, 2))
    assert EmgDecoder(EmgParams(highpass_hz=0.0)).process(x)[-1] == 3
    assert EmgDecoder(EmgParams(highpass_hz=10.0)).process(x)[-1] == 0


def test_calibration_puts_levels_between_rest_and_contraction():
    rng = np.random.default_rng(4)
    p = EmgParams()
    rest_f = 0.01 * rng.standard_normal(6 * FS)
    mvc_f = 0.8 * rng.standard_normal(4 * FS)
    rest_e = 0.02 * rng.standard_normal(6 * FS)
    mvc_e = 0.4 * rng.standard_normal(4 * FS)
    f = calibrate_channel(rest_f, mvc_f, p)
    e = calibrate_channel(rest_e, mvc_e, p)
    assert f.rest_p99 < f.off < f.on < f.mvc_mav
    assert f.mvc_mav == pytest.approx(0.8 * np.sqrt(2 / np.pi), rel=0.1)
    assert e.on < f.on
    q = calibrated_params(p, f, e)
    assert (q.flexor_on, q.extensor_off) == (f.on, e.off)
    # the calibrated decoder stays silent at rest and fires on a 30 % contraction
    dec = EmgDecoder(q)
    rest = np.column_stack([0.01 * rng.standard_normal(4 * FS), 0.02 * rng.standard_normal(4 * FS)])
    assert not dec.process(rest).any()
    act = np.column_stack([0.24 * rng.standard_normal(FS), 0.02 * rng.standard_normal(FS)])
    assert dec.process(act)[-1] == CODE_FLEXOR
    with pytest.raises(ValueError, match="not clearly above rest"):
        calibrate_channel(rest_f, 1.5 * rest_f, p)
    with pytest.raises(ValueError, match="need at least"):
        calibrate_channel(rest_f[:100], mvc_f, p)
