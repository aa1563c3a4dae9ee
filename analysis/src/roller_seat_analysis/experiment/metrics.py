"""Ride-comfort metrics of one plant CSV, computed with the project's ``analysis`` package.

Everything standard-related (Wk weighting, VDV, MTVV, PSD) comes from ``analysis``; this module only picks
the columns, discards an optional transient, and adds the suspension-travel figures of the seat.
"""
from __future__ import annotations

import math

import numpy as np

#: Column names of the plant CSV (plant contract).
COLS = ("t_s", "seat_acc_mps2", "cab_floor_acc_mps2", "seat_defl_m", "seat_rate_mps", "c_semi_Nspm")

#: Metric names in the results table, with units.
METRICS = {
    "a_w_mps2": "ISO 2631-1 Wk-weighted RMS of the seat acceleration, m/s^2",
    "rms_mps2": "unweighted RMS of the seat acceleration (paper Eq. 17 as printed), m/s^2",
    "vdv_mps175": "vibration dose value (Wk), m/s^1.75",
    "mtvv_mps2": "maximum transient vibration value (1 s running RMS, Wk), m/s^2",
    "crest": "crest factor of the Wk-weighted seat acceleration, 1",
    "psd_peak_hz": "frequency of the seat-acceleration PSD maximum in 0.5-4 Hz, Hz",
    "psd_peak_m2ps3": "seat-acceleration PSD maximum in 0.5-4 Hz, (m/s^2)^2/Hz",
    "seat_factor": "ISO 10326-1 SEAT factor a_w(seat)/a_w(cab floor), 1",
    "floor_a_w_mps2": "Wk-weighted RMS of the cab floor under the seat, m/s^2",
    "defl_max_abs_m": "max |seat deflection| (travel used either side of equilibrium), m",
    "defl_p2p_m": "peak-to-peak seat deflection, m",
    "c_semi_mean_Nspm": "mean commanded damping C_semi, N*s/m",
    "defl_p95_abs_m": "95th percentile of |seat deflection| (the fuzzy input e), m",
    "rate_p95_abs_mps": "95th percentile of |seat deflection rate| (the fuzzy input ec), m/s",
    "end_stop_impacts": "entries into the seat's end-stop buffers (1 kHz samples; plant meta.json), 1",
    "end_stop_peak_force_N": "largest end-stop buffer force (plant meta.json), N",
}


def column(data, name: str) -> np.ndarray:
    """One column of whatever ``roller_seat_analysis.logs.read_plant_csv`` returns (mapping or attribute access)."""
    try:
        return np.asarray(data[name], dtype=float)
    except (KeyError, TypeError, IndexError, ValueError):
        return np.asarray(getattr(data, name), dtype=float)


def read_columns(csv_path) -> dict:
    """The plant CSV's columns as float arrays, read and validated by ``roller_seat_analysis.logs.read_plant_csv``."""
    from roller_seat_analysis import logs

    data = logs.read_plant_csv(str(csv_path))
    return {c: column(data, c) for c in COLS}


def sample_rate_hz(t_s: np.ndarray) -> float:
    """Sample rate from the time column (median step), Hz."""
    return float(1.0 / np.median(np.diff(t_s)))


def _weighted_stats(acc_mps2: np.ndarray, fs_hz: float, what: str):
    """ISO 2631-1 Wk statistics (a_w, VDV, MTVV over 1 s, peak) of one record in one filter pass.

    Parameters
    ----------
    acc_mps2 : ndarray
        Acceleration, m/s^2 (finite, non-empty).
    fs_hz : float
        Sample rate, Hz.
    what : str
        Name of the signal in the error message.
    """
    from roller_seat_analysis import iso2631

    a = np.asarray(acc_mps2, dtype=float)
    if a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} is empty or has a non-finite value")
    st = iso2631.WeightedStats(fs_hz, "Wk", tau_s=1.0)
    st.feed(a)
    return st


def metrics_from_columns(cols: dict, skip_s: float = 0.0, psd_resolution_hz: float = 0.1) -> dict:
    """The :data:`METRICS` of one run.

    Parameters
    ----------
    cols : dict of str -> ndarray
        Plant columns (:data:`COLS`), SI units.
    skip_s : float
        Leading transient discarded before any metric, s.
    psd_resolution_hz : float
        Welch resolution of the PSD, Hz (the paper's peaks need 0.1 Hz; a record shorter than
        1/resolution falls back to the record length).
    """
    from roller_seat_analysis import iso2631, spectral

    t = cols["t_s"]
    keep = t >= t[0] + skip_s
    acc = cols["seat_acc_mps2"][keep]
    floor = cols["cab_floor_acc_mps2"][keep]
    defl = cols["seat_defl_m"][keep]
    fs = sample_rate_hz(t)
    res = max(psd_resolution_hz, fs / len(acc)) if len(acc) else psd_resolution_hz
    f, pxx = spectral.psd(acc, fs, resolution_hz=res)
    f_pk, p_pk = spectral.peak(f, pxx, band=(0.5, 4.0))
    # one weighting pass per signal gives a_w, VDV, MTVV and the crest factor (the same numbers as
    # iso2631.a_w/vdv/mtvv/crest_factor, which each filter the record again)
    seat = _weighted_stats(acc, fs, "seat acceleration")
    flo = _weighted_stats(floor, fs, "floor acceleration")
    a_w, floor_a_w = float(seat.a_w), float(flo.a_w)
    out = {
        "a_w_mps2": a_w,
        "rms_mps2": float(iso2631.rms(acc)),
        "vdv_mps175": float(seat.vdv),
        "mtvv_mps2": float(seat.mtvv),
        "crest": float(seat.crest_factor),
        "psd_peak_hz": float(f_pk),
        "psd_peak_m2ps3": float(p_pk),
        "seat_factor": a_w / floor_a_w if floor_a_w > 0 else math.nan,  # ISO 10326-1
        "floor_a_w_mps2": floor_a_w,
        "defl_max_abs_m": float(np.max(np.abs(defl))),
        "defl_p2p_m": float(np.max(defl) - np.min(defl)),
        "c_semi_mean_Nspm": float(np.mean(cols["c_semi_Nspm"][keep])),
        "defl_p95_abs_m": float(np.percentile(np.abs(defl), 95)),
        "rate_p95_abs_mps": float(np.percentile(np.abs(cols["seat_rate_mps"][keep]), 95)),
    }
    return out


def metrics_from_csv(csv_path, skip_s: float = 0.0) -> dict:
    """:func:`metrics_from_columns` of a plant CSV file."""
    return metrics_from_columns(read_columns(csv_path), skip_s=skip_s)
