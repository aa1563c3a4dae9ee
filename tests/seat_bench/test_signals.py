"""The bench's signal analysis against closed-form references: the resampler on an analytic sine, the SEAT of
known signal pairs (ISO 2631-1 Table 3 Wk factors), the sine lock-in and the H1 estimate on a 1-DOF system
simulated by scipy.signal.lsim (the analytic transmissibility (k + icω)/(k − mω² + icω))."""
import math

import numpy as np
import pytest
from scipy import signal

from seat_toolkit.seat_bench import floor_log, signals

M_KG, K_NPM, C_NSPM = 75.0, 6000.0, 300.0


def t_analytic(f_hz):
    w = 2 * math.pi * np.asarray(f_hz)
    return (K_NPM + 1j * C_NSPM * w) / (K_NPM - M_KG * w * w + 1j * C_NSPM * w)


@pytest.mark.parametrize("fs_hz", [160.0, 200.0, 256.0, 512.0, 2000.0, 2048.0])
def test_resampler_against_an_analytic_sine(fs_hz):
    f = 7.3
    t = np.arange(int(20 * fs_hz)) / fs_hz
    y = floor_log.resample_to_grid(np.sin(2 * math.pi * f * t) + 0.2, fs_hz)
    t1 = np.arange(y.size) / 1000.0
    inner = (t1 > 1.0) & (t1 < t[-1] - 1.0)       # the filter's edge transients left out
    ref = np.sin(2 * math.pi * f * t1) + 0.2
    assert y.size == math.ceil(t.size * 1000.0 / fs_hz)
    assert np.max(np.abs(y[inner] - ref[inner])) < 2e-3      # Kaiser(5) pass-band ripple, well below 0.2 %


def test_resampler_refuses_a_rate_off_every_small_ratio():
    # 1000/1.0005003 Hz: the nearest ratio with a denominator <= 1000 (1001/1000) is 5e-4 off
    with pytest.raises(floor_log.BenchError, match="ratio of integers"):
        floor_log.resample_to_grid(np.zeros(100), 1000.0 / 1.0005003)


def test_the_two_resamplers_are_two_jobs():
    """The rate the floor grid refuses (no small ratio to 1000 Hz) the summary's weighting takes: up by the
    integer factor 2 to 1999 Hz, >= 1 kHz, on the log's exact time base (scipy's resample_poly as the reference);
    a 2 kHz log the grid brings down to 1 kHz, the summary leaves as it is."""
    from scipy import signal

    from seat_toolkit.analysis import summary

    fs = 1000.0 / 1.0005003
    x = np.sin(2 * math.pi * 7.3 * np.arange(2000) / fs)
    cols, fs_out, factor = summary._resampled({"t_s": np.arange(2000) / fs, "seat_acc_mps2": x}, fs)
    assert factor == 2 and fs_out == pytest.approx(2 * fs)
    assert np.array_equal(cols["seat_acc_mps2"], signal.resample_poly(x, 2, 1))
    assert np.array_equal(cols["t_s"], np.arange(4000) / (2 * fs))
    with pytest.raises(floor_log.BenchError):
        floor_log.resample_to_grid(x, fs)
    x2 = np.zeros(4000)
    assert floor_log.resample_to_grid(x2, 2000.0).size == 2000
    assert summary._resampled({"t_s": np.arange(4000) / 2000.0, "seat_acc_mps2": x2}, 2000.0)[2] == 1


def test_seat_of_a_scaled_pair_is_the_scale():
    fs = 1000.0
    x = signals.broadband_floor(30.0, 4, fs)
    aw_f, aw_s, sf = signals.seat_values(0.37 * x, x, fs)
    assert sf == pytest.approx(0.37, rel=1e-12)
    assert aw_s == pytest.approx(0.37 * aw_f, rel=1e-12)


def test_seat_of_two_sines_follows_the_wk_table():
    # floor 1 Hz amplitude 1 (Wk 0.482), seat 8 Hz amplitude 0.5 (Wk 1.036): SEAT = 0.5*1.036/0.482
    fs = 1000.0
    t = np.arange(int(200 * fs)) / fs
    sf = signals.seat_values(0.5 * np.sin(2 * math.pi * 8 * t), np.sin(2 * math.pi * 1 * t), fs, skip_s=20.0)[2]
    assert sf == pytest.approx(0.5 * 1.036 / 0.482, rel=0.02)   # the weighting's own tolerance (ISO 8041)


def simulate(a, fs):
    sys_ = signal.StateSpace([[0, 1], [-K_NPM / M_KG, -C_NSPM / M_KG]], [[0], [-1]],
                             [[-K_NPM / M_KG, -C_NSPM / M_KG]], [[0]])
    t = np.arange(a.size) / fs
    return signal.lsim(sys_, a, t)[1]


@pytest.mark.parametrize("f_hz", [0.8, 1.42, 3.0])
def test_sine_transmissibility_against_the_analytic_1dof(f_hz):
    fs = 1000.0
    t = np.arange(int(30 * fs)) / fs
    a = 2.0 * np.sin(2 * math.pi * f_hz * t)
    tr = signals.sine_transmissibility(simulate(a, fs), a, fs, f_hz, settle_s=15.0)
    assert tr == pytest.approx(abs(t_analytic(f_hz)), rel=2e-3)


def test_h1_against_the_analytic_1dof():
    fs = 1000.0
    a = signals.broadband_floor(400.0, 7, fs)
    f, h1, coh = signals.h1_estimate(a, simulate(a, fs), fs)
    ok = (f >= 0.7) & (f <= 15.0)
    assert np.all(coh[ok] > 0.97)   # the estimate's bias: the 0.5 s impulse response in 16 s segments
    ref = t_analytic(f[ok])
    # leakage bias of the Hann-windowed estimate at the resonance (Δf 0.061 Hz, half-power width 0.64 Hz)
    assert np.max(np.abs(np.abs(h1[ok]) / np.abs(ref) - 1)) < 0.02
    assert np.max(np.abs(np.angle(h1[ok] / ref))) < 0.03


def test_resonance_of_a_sweep():
    f = signals.sweep_frequencies(0.5, 4.0, 0.25)
    assert f[0] == 0.5 and f[-1] == 4.0 and len(f) == 15
    assert signals.resonance([1.0, 1.25, 1.5, 1.75], [1.2, 2.6, 2.4, 1.1]) == (1.25, 2.6)
    assert signals.refine_frequencies(1.5, 0.25, 0.5) == [1.375, 1.4375, 1.5625, 1.625]
