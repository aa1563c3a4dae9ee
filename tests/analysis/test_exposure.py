"""The standards' decision rules (seat_toolkit.analysis.exposure) against independent references.

* the digital seat-to-spine filter against the analog H(jw) of ISO 2631-5:2018 Formula 1, built here from the
  zero/pole description with scipy.signal.freqs (not the module's own polynomial);
* D_z of hand-worked peaks, of a steady sine (peaks |H(f)| A, f T of them), chunked = whole;
* each ISO 2631-1 §6.2.1 / §6.3.3 branch on hand numbers and on constructed signals (a sine: crest sqrt 2,
  a_w governs; an impulse train: VDV governs);
* the 2002/44/EC hours against hand numbers;
* the new keys in seat-analysis summary --json (plant record, field CSV) and in plant_metrics;
* ISO 2631-5 Annex C: R on hand numbers (one and two years), proportional to S_d, Table C.2 against Table C.1's
  Weibull, the working life's ranges, R in the summary against the formula written out here.
"""
import json
import math

import numpy as np
import pytest
from scipy import signal

from seat_toolkit import cli
from seat_toolkit.analysis import exposure, iso2631, metrics, summary

ZERO = (34.0, 0.35)                                    # (w rad/s, zeta), ISO 2631-5:2018 Formula 1
POLES = ((31.0, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40), (380.0, 0.75), (420.0, 0.65))
NEW_KEYS = ("iso2631_5_dz_mps2", "governing_metric", "governing_reason", "hours_to_action_a8_h",
            "hours_to_limit_a8_h", "hours_to_action_vdv_h", "hours_to_limit_vdv_h")


def analog_h(f_hz):
    """H(j 2 pi f) from the zero and pole pairs: (s^2 + 2 z w s + w^2) / w^2 each."""
    num = np.array([1.0, 2 * ZERO[1] * ZERO[0], ZERO[0] ** 2]) / ZERO[0] ** 2
    den = np.array([1.0])
    for w, z in POLES:
        den = np.polymul(den, np.array([1.0, 2 * z * w, w * w]) / (w * w))
    _, h = signal.freqs(num, den, worN=2 * np.pi * np.asarray(f_hz, float))
    return h


@pytest.mark.parametrize("fs_hz, tol", [(1000.0, 0.003), (500.0, 0.012), (2000.0, 0.001)])
def test_digital_filter_matches_the_analog_transfer_function(fs_hz, tol):
    f = np.array([0.1, 0.5, 1.0, 2.0, 4.0, 5.0, 8.0, 12.5, 20.0, 30.0, 40.0])
    _, hd = signal.sosfreqz(exposure.spine_sos(fs_hz), worN=f, fs=fs_hz)
    ha = analog_h(f)
    assert np.max(np.abs(np.abs(hd) / np.abs(ha) - 1)) < tol
    assert np.max(np.abs(np.angle(hd / ha))) < 30 * tol          # 0.03 rad at 1 kHz
    assert abs(analog_h([0.0])[0] - 1) < 1e-12                     # unity at 0 Hz
    np.testing.assert_allclose(exposure.spine_gain(f), ha, rtol=1e-12)
    if fs_hz == 1000.0:                                             # where |H| is 0.054: 2.5 %
        _, h60 = signal.sosfreqz(exposure.spine_sos(fs_hz), worN=[60.0], fs=fs_hz)
        assert abs(abs(h60[0]) / abs(analog_h([60.0])[0]) - 1) < 0.03


def test_too_low_a_rate_is_refused():
    with pytest.raises(ValueError, match="500 Hz"):
        exposure.spine_sos(400.0)


def test_steady_sine_response_amplitude_and_phase():
    fs, f = 1000.0, 5.0
    t = np.arange(20000) / fs
    y = exposure.spine_response(np.sin(2 * np.pi * f * t), fs)
    h = analog_h([f])[0]
    ref = abs(h) * np.sin(2 * np.pi * f * t + np.angle(h))
    late = t > 5.0                                                  # the transient gone
    assert np.max(np.abs(y[late] - ref[late])) < 0.01 * abs(h)         # the 0.006 rad phase error at 5 Hz


def test_hand_worked_peaks_and_dose():
    y = np.array([0.0, 1.0, 2.0, 1.0, -1.0, -2.0, 3.0, 0.0, 0.5, -1.0, 0.2])
    np.testing.assert_array_equal(exposure.positive_peaks(y), [2.0, 3.0, 0.5, 0.2])
    assert exposure.dose_from_peaks([2.0, 3.0, 0.5]) == pytest.approx(1.07 * (64 + 729 + 0.015625) ** (1 / 6))
    assert exposure.dose_from_peaks([]) == 0.0
    assert exposure.positive_peaks(-np.ones(5)).size == 0


def test_dose_of_a_steady_sine_on_an_offset():
    fs, f, amp, dur = 1000.0, 2.0, 1.5, 100.0
    t = np.arange(int(dur * fs)) / fs
    dz = exposure.iso2631_5_dz(9.81 + amp * np.sin(2 * np.pi * f * t), fs)   # 1 g offset removed
    ref = 1.07 * amp * abs(analog_h([f])[0]) * (f * dur) ** (1 / 6)
    assert dz == pytest.approx(ref, rel=0.01)


@pytest.mark.parametrize("chunk", [1, 7, 333, 4096])
def test_chunked_dose_equals_the_whole(chunk):
    fs = 1000.0
    rng = np.random.default_rng(3)
    x = rng.standard_normal(12000) + np.repeat(rng.standard_normal(120), 100)
    d = exposure.SpineDose(fs, dc_window=x.size)
    for i in range(0, x.size, chunk):
        d.feed(x[i:i + chunk])
    whole = exposure.dose_from_peaks(exposure.positive_peaks(exposure.spine_response(x, fs)))
    assert d.dz_mps2 == pytest.approx(whole, rel=1e-12)
    assert exposure.iso2631_5_dz(x, fs) == pytest.approx(whole, rel=1e-12)


def test_daily_dose_and_stress_hand_numbers():
    assert exposure.daily_dose(1.0, 8 * 3600 / 64) == pytest.approx(2.0)          # 64^(1/6) = 2
    assert exposure.daily_dose(3.0, 3600.0, daily_s=3600.0) == pytest.approx(3.0)
    assert exposure.compressive_stress_MPa(2.0) == pytest.approx(0.058)
    assert exposure.compressive_stress_MPa(2.0, "female") == pytest.approx(0.050)
    with pytest.raises(ValueError, match="duration_s"):
        exposure.daily_dose(1.0, 0.0)
    with pytest.raises(ValueError, match="sex"):
        exposure.compressive_stress_MPa(1.0, "x")


@pytest.mark.parametrize("args, text", [
    ((1.0, 1.0, 10.0, 1.0, 1.0), "crest factor 10 > 9"),
    ((1.0, 1.0, 3.0, 1.6, 1.0), "MTVV/a_w 1.6 > 1.5"),
    ((1.0, 3.6, 3.0, 1.0, 16.0), "VDV/(a_w T^1/4) 1.8 > 1.75"),        # 3.6 / (1 * 16^0.25) = 1.8
])
def test_each_branch_names_its_ratio(args, text):
    metric, why = exposure.governing(*args)
    assert metric == "vdv" and text in why


def test_at_the_limits_a_w_governs():
    metric, why = exposure.governing(1.0, 1.75 * 16 ** 0.25, 9.0, 1.5, 16.0)
    assert metric == "a_w" and "basic" in why
    assert exposure.governing(0.0, 0.0, 0.0, 0.0, 1.0)[0] == "a_w"
    with pytest.raises(ValueError, match="duration_s"):
        exposure.governing(1.0, 1.0, 1.0, 1.0, -1.0)
    with pytest.raises(ValueError, match="a_w_mps2"):
        exposure.governing(math.nan, 1.0, 1.0, 1.0, 1.0)


def _iso2631_1(x, fs):
    return (iso2631.a_w(x, fs), iso2631.vdv(x, fs), iso2631.crest_factor(x, fs), iso2631.mtvv(x, fs))


def test_sine_a_w_governs_impulse_train_vdv_governs():
    fs = 1000.0
    t = np.arange(60000) / fs
    aw, vdv, cf, mtvv = _iso2631_1(np.sin(2 * np.pi * 4.0 * t), fs)
    assert cf == pytest.approx(math.sqrt(2), rel=0.05)
    assert exposure.governing(aw, vdv, cf, mtvv, 60.0)[0] == "a_w"
    x = 0.05 * np.random.default_rng(1).standard_normal(t.size)
    for k in range(2000, t.size, 10000):                           # a 50 m/s^2 20 ms half-sine every 10 s
        x[k:k + 20] += 50 * np.sin(np.pi * np.arange(20) / 20)
    aw, vdv, cf, mtvv = _iso2631_1(x, fs)
    metric, why = exposure.governing(aw, vdv, cf, mtvv, 60.0)
    assert metric == "vdv" and "crest factor" in why and "MTVV/a_w" in why


def test_hours_to_the_directive_values_hand_numbers():
    h = exposure.exposure_hours(1.0, 4.55, 1800.0)
    assert h["hours_to_action_a8_h"] == pytest.approx(8 * 0.25)            # 8 h (0.5 / 1)^2
    assert h["hours_to_limit_a8_h"] == pytest.approx(8 * 1.3225)           # 8 h (1.15 / 1)^2
    assert h["hours_to_action_vdv_h"] == pytest.approx(0.5 * 16)           # 0.5 h (9.1 / 4.55)^4
    assert h["hours_to_limit_vdv_h"] == pytest.approx(0.5 * (21 / 4.55) ** 4)
    # consistency: at those hours A(8) and the VDV scaled by T^1/4 are the values
    assert iso2631.daily_exposure_A8(1.0, h["hours_to_action_a8_h"]).a8_mps2 == pytest.approx(0.5)
    assert 4.55 * (h["hours_to_limit_vdv_h"] * 3600 / 1800.0) ** 0.25 == pytest.approx(21.0)
    assert exposure.exposure_hours(0.0, 0.0, 10.0)["hours_to_limit_vdv_h"] == math.inf


def test_summary_json_has_the_new_keys_for_a_plant_record_and_a_field_csv(tmp_path, write_csv, capsys):
    t = np.arange(20000) / 1000.0
    seat = np.sin(2 * np.pi * 3.0 * t)
    plant = write_csv(tmp_path / "run.csv", t, seat, 0.8 * seat)
    field = tmp_path / "logger.csv"
    t512 = np.arange(20 * 512) / 512.0
    with open(field, "w") as fh:
        fh.write("time,accZ\n")
        np.savetxt(fh, np.column_stack([t512, np.sin(2 * np.pi * 3.0 * t512)]), fmt="%.9g", delimiter=",")
    for argv in ([plant], [field, "--time-col", "time", "--acc-col", "accZ"]):
        assert cli.main(["summary", "--json", *map(str, argv)]) == 0
        d = json.loads(capsys.readouterr().out)[0]
        assert all(k in d for k in NEW_KEYS), argv
        assert d["governing_metric"] == "a_w"
        # a 1 m/s^2 3 Hz sine: D_z = 1.07 |H(3 Hz)| (3 Hz * 20 s)^(1/6) (the filter's start: 1.5 %)
        assert d["iso2631_5_dz_mps2"] == pytest.approx(1.07 * abs(analog_h([3.0])[0]) * 60 ** (1 / 6), rel=0.015)
        assert d["hours_to_action_a8_h"] == pytest.approx(8 * (0.5 / d["a_w_mps2"]) ** 2)
    assert cli.main(["summary", str(plant)]) == 0
    assert "ISO 2631-5" in capsys.readouterr().out


def test_plant_metrics_gain_the_dose_and_the_vdv_duration(tmp_path, write_csv):
    fs = 1000.0
    t = np.arange(15000) / fs
    seat = np.sin(2 * np.pi * 2.5 * t) + 0.1 * np.random.default_rng(5).standard_normal(t.size)
    cols = {"t_s": t, "seat_acc_mps2": seat, "cab_floor_acc_mps2": seat, "seat_defl_m": 0 * t,
            "seat_rate_mps": 0 * t, "c_semi_Nspm": 0 * t + 1000}
    m = metrics.plant_metrics(cols, fs_hz=fs, skip_s=5.0)
    assert {"iso2631_5_dz_mps2", "vdv_duration_s"} <= set(metrics.METRICS) and set(metrics.METRICS) >= set(m)
    assert m["vdv_duration_s"] == pytest.approx(10.0)
    assert m["iso2631_5_dz_mps2"] == pytest.approx(exposure.iso2631_5_dz(seat[t >= 5.0], fs), rel=1e-12)
    s = summary.summarize(write_csv(tmp_path / "r.csv", t, seat))
    assert s.iso2631_5_dz_mps2 == pytest.approx(exposure.iso2631_5_dz(seat, fs), rel=1e-6)


def test_causal_filter_dose_equals_the_frequency_domain_dose_of_a_shock_train():
    """The frequency-domain route (FFT x analog H, inverse FFT: exact for a periodic record, the public
    implementations' method) and the causal digital filter give the same D_z (they agree to 0.05 %)."""
    fs = 1000.0
    t = np.arange(60000) / fs
    x = 0.6 * np.sin(2 * np.pi * 2.5 * t) + 0.3 * np.sin(2 * np.pi * 7 * t + 1)
    for k in range(3000, t.size, 6000):                              # a 20 m/s^2 40 ms half-sine every 6 s
        x[k:k + 40] += 20 * np.sin(np.pi * np.arange(40) / 40)
    spec = np.fft.rfft(x - x.mean())
    y = np.fft.irfft(spec * analog_h(np.fft.rfftfreq(x.size, 1 / fs)), n=x.size)
    peaks = y[1:-1][(y[1:-1] > 0) & (y[1:-1] >= y[:-2]) & (y[1:-1] > y[2:])]   # local maxima > 0 ...
    big = peaks[peaks > 0.05 * peaks.max()]                         # ... whose 6th powers carry the dose
    ref = 1.07 * np.sum(big ** 6) ** (1 / 6)
    assert exposure.iso2631_5_dz(x, fs) == pytest.approx(ref, rel=0.005)


def test_a_streamed_record_longer_than_the_dc_window(tmp_path, write_csv):
    """A 70 s plant CSV (streamed): the mean removed is that of its first 65536 samples, then the same dose
    as the whole record's (within 0.5 %) for a signal without drift."""
    fs = 1000.0
    t = np.arange(70000) / fs
    seat = 0.2 + np.sin(2 * np.pi * 1.7 * t) + 0.2 * np.random.default_rng(9).standard_normal(t.size)
    seat = np.round(seat, 6)                                        # exactly what %.9g writes and reads
    s = summary.summarize(write_csv(tmp_path / "long.csv", t, seat))
    d = exposure.SpineDose(fs, dc_window=exposure.DC_WINDOW_SAMPLES)
    d.feed(seat)
    assert s.iso2631_5_dz_mps2 == pytest.approx(d.dz_mps2, rel=1e-9)
    assert s.iso2631_5_dz_mps2 == pytest.approx(exposure.iso2631_5_dz(seat, fs), rel=5e-3)   # 0.27 %


# ISO 2631-5:2018 Annex C by hand (the constants as the module text cites them: 6.75 MPa, age slopes 0.052 /
# 0.039 MPa per year, m_z 0.029 / 0.025, g 9.81, Weibull (1.613, 2.799) / (0.959, 3.709)).
# One year from age 20, 240 days, S_d 0.5 MPa, male: 240^(1/6) = 2.492883, S_u - S_stat = 6.75 - 1.04 - 0.28449
# = 5.42551 MPa, R = 0.5 x 2.492883 / 5.42551 = 0.229737.  Two years add age 21 (5.37351 MPa): 0.259134.
# Female, one year: 6.75 - 0.78 - 0.24525 = 5.72475 MPa, R = 0.217729.
@pytest.mark.parametrize("sex, years, r", [("male", 1, 0.229737), ("male", 2, 0.259134), ("female", 1, 0.217729)])
def test_risk_factor_hand_numbers(sex, years, r):
    career = exposure.Career(start_age_y=20, years=years, days_per_year=240)
    assert exposure.risk_factor_R(0.5, sex, career) == pytest.approx(r, rel=1e-5)


def test_risk_factor_is_proportional_to_the_stress_and_grows_with_age_and_years():
    c = exposure.DEFAULT_CAREER
    r1 = exposure.risk_factor_R(0.1, "male", c)
    assert exposure.risk_factor_R(0.3, "male", c) == pytest.approx(3 * r1)
    assert exposure.risk_factor_R(0.1, "male", exposure.Career(30, 40, 240)) > r1     # an older spine
    assert exposure.risk_factor_R(0.1, "male", exposure.Career(20, 41, 240)) > r1     # one more year
    assert exposure.risk_factor_R(0.0, "male", c) == 0.0
    # a 64th of the days: N^(1/6) halves
    assert exposure.risk_factor_R(0.1, "male", exposure.Career(20, 40, 3.75)) == pytest.approx(r1 / 2, rel=1e-12)


def test_table_c2_is_the_weibull_of_table_c1():
    """Table C.2's R values (10 / 50 / 90 %) against Formula C.5 with Table C.1's coefficients: two tables of
    the source agree to within 0.4 percentage points."""
    for sex, rs in exposure.TABLE_C2_R.items():
        for r, p in zip(rs, (0.10, 0.50, 0.90)):
            assert exposure.injury_probability(r, sex) == pytest.approx(p, abs=0.004), (sex, r)
    assert exposure.injury_probability(0.0) == 0.0
    assert exposure.injury_probability(1.613) == pytest.approx(1 - math.exp(-1))       # R = alpha


@pytest.mark.parametrize("kw, text", [
    ({"start_age_y": 14}, "start_age_y must be a number in \\[15, 65\\]"),
    ({"years": 0}, "years must be a number in \\[1, 50\\]"),
    ({"years": 2.5}, "whole number"),
    ({"days_per_year": float("nan")}, "days_per_year"),
    ({"start_age_y": 60, "years": 21}, "below 80"),
])
def test_career_out_of_range_is_refused(kw, text):
    with pytest.raises(ValueError, match=text):
        exposure.Career(**kw)


def test_summary_reports_r_for_the_stated_career(tmp_path, write_csv, capsys):
    t = np.arange(20000) / 1000.0
    plant = write_csv(tmp_path / "run.csv", t, np.sin(2 * np.pi * 3.0 * t), 0.8 * np.sin(2 * np.pi * 3.0 * t))
    assert cli.main(["summary", "--json", str(plant), "--career", "25:10:200"]) == 0
    d = json.loads(capsys.readouterr().out)[0]
    assert d["iso2631_5_career"] == "from age 25 for 10 years of 200 days"
    # R from the summary's own S_d by the hand formula (male): S_d N^(1/6) [sum (S_u,i - S_stat)^-6]^(1/6)
    margins = [6.75 - 0.052 * (25 + i) - 0.029 * 9.81 for i in range(10)]
    r = d["iso2631_5_sd_male_MPa"] * 200 ** (1 / 6) * sum(m ** -6 for m in margins) ** (1 / 6)
    assert d["iso2631_5_risk_R_male"] == pytest.approx(r, rel=1e-9)
    assert d["iso2631_5_injury_p_male"] == pytest.approx(1 - math.exp(-(r / 1.613) ** 2.799), rel=1e-9)
    assert d["iso2631_5_risk_R_female"] > 0
    assert cli.main(["summary", str(plant), "--career", "20:55:240"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--career" in err and "[1, 50]" in err
