"""The standards' decision rules on a seat-acceleration record: which ISO 2631-1 metric governs, the
ISO 2631-5:2018 acceleration dose of the shocks, and the hours to the EU 2002/44/EC values.

* ISO 2631-1:1997 §6.2.1 / §6.3.3: where the crest factor exceeds 9, MTVV/a_w exceeds 1.5 or
  VDV/(a_w T^1/4) exceeds 1.75, the basic (RMS) method under-rates the shocks and the VDV governs
  (:func:`governing`).
* ISO 2631-5:2018 clause 5 (vertical, seated): the seat acceleration, its mean removed, goes through the
  seat-to-spine transfer function (one complex zero pair, six complex pole pairs, unity at 0 Hz)

      H(s) = (1 + 2 z0 s/w0 + (s/w0)^2) / prod_k (1 + 2 zk s/wk + (s/wk)^2),   w in rad/s

  with (w0, z0) = (34, 0.35) and (wk, zk) = (31, 0.21), (230, 0.88), (260, 0.80), (320, 0.40), (380, 0.75),
  (420, 0.65) (:data:`SPINE_ZERO`, :data:`SPINE_POLES`); the dose D_z = 1.07 (sum A_i^6)^(1/6) sums the
  positive peaks A_i of the response between zero crossings (:func:`iso2631_5_dz`); the daily dose
  D_zd = D_z (t_d/t_m)^(1/6) (:func:`daily_dose`); Annex C's daily compressive stress S_d = m_z D_zd
  (:func:`compressive_stress_MPa`); Annex C's risk factor R over a working life (:func:`risk_factor_R`,
  Formulae C.3/C.4: R = [sum_i (S_d N^(1/6) / (S_u,i - S_stat))^6]^(1/6), the ultimate strength
  S_u,i = 6.75 MPa - S_age (b + i) falling with age, the static stress S_stat = m_z g) and its Weibull
  probability of lumbar injury P = 1 - exp(-(R/alpha)^beta) (:func:`injury_probability`, Formula C.5, Table C.1)
  for a stated working life (:class:`Career`).  The withdrawn 2004 edition (z response by a recurrent neural network, x and
  y by single-degree-of-freedom models, the three axes combined in S_ed) is NOT what this implements.
* Directive 2002/44/EC, Art. 3(2) (whole body; public on EUR-Lex): action value A(8) = 0.5 m/s^2 or VDV
  9.1 m/s^1.75, limit value A(8) = 1.15 m/s^2 or VDV 21 m/s^1.75.  A(8) = a_w sqrt(T / 8 h) (vertical, k = 1), so a_w reaches A(8) = A
  after 8 h (A/a_w)^2; the VDV grows with T^1/4, so it reaches V after T_meas (V/VDV_meas)^4
  (:func:`exposure_hours`).

The ISO texts are paywalled: the transfer-function coefficients, 1.07, m_z and the Annex C constants (6.75 MPa,
the age slopes, the Weibull coefficients, Table C.2's R at 10/50/90 % probability) are those of the public
description of the 2018 edition in the PyPI package phonometry 3.3.0 (module
``phonometry.vibration.multiple_shock_vibration``, "clause 5.2, Formula 1", "Formula C.4", "Table C.1"); they
were not checked against the standard itself.  Annex C has the form of the 2004 edition's Annex B as the
literature reproduces it (6.75 MPa less an age term, the same sixth-power sum over the years; e.g. S. Alem,
Industrial Health 43, 2005, cited from memory), whose age slope (0.066 MPa/year) and static stress (0.25 MPa)
differ.  ISO 2631-5 sets no limit on R: the figure is shown without a verdict, with Table C.2's R values
beside it.  The ISO 2631-1 ratios (9, 1.5, 1.75) are the standard's, reproduced in the literature
(e.g. M. J. Griffin, J. Sound Vib. 215(4), 1998); the ISO text itself is paywalled.

Discretisation: each analog second-order section (the zero pair with the 31 rad/s pole pair, prewarped at
sqrt(34 * 31) rad/s; each other pole pair prewarped at its own w_k) by the bilinear transform, as
:func:`seat_toolkit.analysis.iso2631.weighting_sos` does.  At 1 kHz the digital gain is within 0.3 % of the
analog |H| up to 40 Hz (phase within 0.03 rad), 2.5 % at 60 Hz and 10 % at 80 Hz, where |H| is 0.054 and
0.0056; at 500 Hz (:data:`SPINE_MIN_FS_HZ`) 1.1 % up to 40 Hz (``tests/analysis/test_exposure.py``).  The filter
is causal (the response follows the seat acceleration in time) and starts at rest.

Units: accelerations and doses in m/s^2, VDV in m/s^1.75, times in s, hours in h, stress in MPa.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SPINE_ZERO", "SPINE_POLES", "SPINE_MIN_FS_HZ", "DZ_FACTOR", "MZ_MALE_MPA_PER_MPS2",
           "MZ_FEMALE_MPA_PER_MPS2", "EU_ACTION_A8_MPS2", "EU_LIMIT_A8_MPS2", "EU_ACTION_VDV_MPS175", "EU_LIMIT_VDV_MPS175", "CREST_LIMIT",
           "MTVV_RATIO_LIMIT", "VDV_RATIO_LIMIT", "DC_WINDOW_SAMPLES", "spine_gain", "spine_sos", "spine_response", "positive_peaks",
           "dose_from_peaks", "SpineDose", "iso2631_5_dz", "daily_dose", "compressive_stress_MPa", "governing",
           "exposure_hours", "G_MPS2", "SU_INTERCEPT_MPA", "SU_AGE_SLOPE_MPA_PER_Y", "WEIBULL_ALPHA_BETA",
           "TABLE_C2_R", "Career", "DEFAULT_CAREER", "risk_factor_R", "injury_probability"]

#: ISO 2631-5:2018 clause 5.2 seat-to-spine transfer function: the zero pair (w0 in rad/s, damping ratio z0).
SPINE_ZERO = (34.0, 0.35)
#: ... and its six pole pairs (w_k in rad/s, damping ratio z_k).
SPINE_POLES = ((31.0, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40), (380.0, 0.75), (420.0, 0.65))
#: Lowest sample rate for the spine filter, Hz (gain error 1.1 % up to 40 Hz there; see the module text).
SPINE_MIN_FS_HZ = 500.0
#: ISO 2631-5:2018 Formula 3: D_z = 1.07 (sum A_i^6)^(1/6).
DZ_FACTOR = 1.07
#: ISO 2631-5:2018 Annex C: m_z, MPa of lumbar compressive stress per m/s^2 of dose (male / female).
MZ_MALE_MPA_PER_MPS2 = 0.029
MZ_FEMALE_MPA_PER_MPS2 = 0.025
#: ISO 2631-5:2018 Annex C: the acceleration of gravity in the static stress S_stat = m_z g, m/s^2.
G_MPS2 = 9.81
#: Formula C.4: the ultimate strength of the lumbar spine S_u = 6.75 MPa - S_age x age (age in years).
SU_INTERCEPT_MPA = 6.75
SU_AGE_SLOPE_MPA_PER_Y = {"male": 0.052, "female": 0.039}
#: Formula C.5 / Table C.1: P = 1 - exp(-(R/alpha)^beta), (alpha, beta) by sex.
WEIBULL_ALPHA_BETA = {"male": (1.613, 2.799), "female": (0.959, 3.709)}
#: Table C.2: R at 10 %, 50 % and 90 % probability of lumbar injury, by sex (informative; not a limit).
TABLE_C2_R = {"male": (0.72, 1.42, 2.17), "female": (0.52, 0.87, 1.20)}
#: Directive 2002/44/EC Art. 3(2): whole-body VDV action and limit values, m/s^1.75.
EU_ACTION_VDV_MPS175 = 9.1
EU_LIMIT_VDV_MPS175 = 21.0
#: Directive 2002/44/EC Art. 3(2): whole-body A(8) action and limit values, m/s^2.
EU_ACTION_A8_MPS2 = 0.5
EU_LIMIT_A8_MPS2 = 1.15
#: ISO 2631-1:1997 §6.2.1: above this crest factor the basic method is not sufficient.
CREST_LIMIT = 9.0
#: ISO 2631-1:1997 §6.3.3: the ratios above which the additional methods (VDV, MTVV) are to be used.
MTVV_RATIO_LIMIT = 1.5
VDV_RATIO_LIMIT = 1.75
#: Samples whose mean is removed before the spine filter when a record is streamed (65.5 s at 1 kHz);
#: :func:`iso2631_5_dz` removes the mean of the whole record.
DC_WINDOW_SAMPLES = 65536


def _sections_s() -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Analog second-order sections ``(b(s), a(s), prewarp_rad_s)`` of H, polynomials in s, highest power
    first, each with unit DC gain."""
    def quad(w, z):
        return np.array([1.0 / (w * w), 2.0 * z / w, 1.0])
    (w0, z0), (w1, z1) = SPINE_ZERO, SPINE_POLES[0]
    secs = [(quad(w0, z0), quad(w1, z1), math.sqrt(w0 * w1))]
    secs += [(np.array([0.0, 0.0, 1.0]), quad(w, z), w) for w, z in SPINE_POLES[1:]]
    return secs


def spine_gain(f_hz) -> np.ndarray:
    """The analog seat-to-spine transfer function H(j 2 pi f) (complex, unity at 0 Hz).

    Parameters
    ----------
    f_hz : float or array_like
        Frequency in Hz.

    Returns
    -------
    numpy.ndarray of complex
        H, dimensionless, shape of `f_hz`.
    """
    s = 2j * math.pi * np.asarray(f_hz, dtype=float)
    h = np.ones_like(s)
    for b, a, _ in _sections_s():
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return h


def spine_sos(fs_hz: float) -> np.ndarray:
    """Digital second-order sections of the seat-to-spine filter at `fs_hz` (``scipy.signal.sosfilt`` layout).

    Parameters
    ----------
    fs_hz : float
        Sample rate in Hz, >= :data:`SPINE_MIN_FS_HZ`.

    Returns
    -------
    numpy.ndarray, shape (6, 6)
        The sections (a fresh array each call).

    Raises
    ------
    ValueError
        Rate below :data:`SPINE_MIN_FS_HZ` or not finite.
    """
    if not (math.isfinite(fs_hz) and fs_hz >= SPINE_MIN_FS_HZ):
        raise ValueError(f"sample rate {fs_hz!r} Hz too low for the ISO 2631-5 spine filter "
                         f"(allowed >= {SPINE_MIN_FS_HZ:g} Hz)")
    return _sos_designed(float(fs_hz)).copy()


@functools.lru_cache(maxsize=16)
def _sos_designed(fs_hz: float) -> np.ndarray:
    from scipy import signal

    rows = []
    for b, a, wp in _sections_s():
        # bilinear s = K (z-1)/(z+1) with K = wp / tan(wp / (2 fs)) (prewarped): scipy's K is 2 fs_eff
        fs_eff = wp / (2.0 * math.tan(wp / (2.0 * fs_hz)))
        bz, az = signal.bilinear(b, a, fs=fs_eff)
        bz = np.concatenate([np.zeros(3 - len(bz)), bz])
        rows.append(np.concatenate([bz / az[0], az / az[0]]))
    sos = np.array(rows)
    sos.setflags(write=False)
    return sos


def _check(x, what: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise ValueError(f"{what} must be a 1-D array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what} has non-finite values (allowed: finite numbers)")
    return a


def spine_response(seat_acc_mps2, fs_hz: float) -> np.ndarray:
    """The spinal response A_z(t) of ISO 2631-5:2018 Formula 2: the seat acceleration, its mean removed,
    through the causal digital seat-to-spine filter (:func:`spine_sos`), starting at rest.

    Parameters
    ----------
    seat_acc_mps2 : array_like, 1-D
        Vertical seat acceleration, m/s^2.
    fs_hz : float
        Sample rate, Hz (>= :data:`SPINE_MIN_FS_HZ`).

    Returns
    -------
    numpy.ndarray
        A_z in m/s^2, same length.
    """
    from scipy import signal

    a = _check(seat_acc_mps2, "seat acceleration")
    sos = spine_sos(fs_hz)
    return signal.sosfilt(sos, a - a.mean()) if a.size else a.copy()


def positive_peaks(response_mps2) -> np.ndarray:
    """The positive peaks A_i of a response: the maximum of each run of samples > 0 between zero crossings.

    Parameters
    ----------
    response_mps2 : array_like, 1-D
        The response, m/s^2.

    Returns
    -------
    numpy.ndarray
        The peaks in order of occurrence, m/s^2 (empty if no sample is > 0).
    """
    y = _check(response_mps2, "response")
    return _run_maxima(y, y > 0.0)


def _run_maxima(y: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """Maximum of each run of True in `pos` (over `y`): each run's maximum is that of the stretch from its
    start to the next run's start, as the samples between are <= 0."""
    starts = np.flatnonzero(pos[1:] & ~pos[:-1]) + 1
    if pos.size and pos[0]:
        starts = np.concatenate([[0], starts])
    return np.maximum.reduceat(y, starts) if starts.size else np.zeros(0)


def dose_from_peaks(peaks_mps2) -> float:
    """ISO 2631-5:2018 Formula 3: D_z = 1.07 (sum A_i^6)^(1/6).

    Parameters
    ----------
    peaks_mps2 : array_like
        Positive response peaks A_i, m/s^2.

    Returns
    -------
    float
        D_z in m/s^2 (0 for no peaks).
    """
    p = np.asarray(peaks_mps2, dtype=float).ravel()
    if p.size == 0:
        return 0.0
    m = float(p.max())                 # scaled: sum of sixth powers without overflow
    return DZ_FACTOR * m * float(np.sum((p / m) ** 6)) ** (1.0 / 6.0) if m > 0 else 0.0


class SpineDose:
    """Streaming ISO 2631-5:2018 dose D_z: feed chunks of the seat acceleration, read :attr:`dz_mps2`.

    The mean removed is that of the first ``dc_window`` samples (the whole record if shorter: the first
    chunks are held until then), so a record of at most ``dc_window`` samples gives exactly
    :func:`iso2631_5_dz`.  Memory: at most ``dc_window`` samples.

    Parameters
    ----------
    fs_hz : float
        Sample rate, Hz (>= :data:`SPINE_MIN_FS_HZ`).
    dc_window : int
        Samples whose mean is removed (default :data:`DC_WINDOW_SAMPLES`).
    """

    def __init__(self, fs_hz: float, dc_window: int = DC_WINDOW_SAMPLES):
        from scipy import signal

        self.sos = spine_sos(fs_hz)
        self.zi = np.zeros((self.sos.shape[0], 2))
        self.dc_window = int(dc_window)
        self.held: list[np.ndarray] = []
        self.n_held = 0
        self.mean_mps2: float | None = None
        self.sum6 = 0.0            # sum of (A_i / scale)^6 of the closed runs
        self.scale = 0.0           # largest peak so far, m/s^2 (keeps sum6 finite)
        self.run_max = -math.inf   # max of the open positive run (-inf: none open)
        self.n = 0
        self._sosfilt = signal.sosfilt

    def feed(self, seat_acc_mps2) -> None:
        """Add consecutive samples of the seat acceleration, m/s^2."""
        a = _check(seat_acc_mps2, "seat acceleration")
        self.n += a.size
        if self.mean_mps2 is None:
            self.held.append(a.copy())
            self.n_held += a.size
            if self.n_held >= self.dc_window:
                self._release()
            return
        self._filter(a)

    def _release(self) -> None:
        x = np.concatenate(self.held) if self.held else np.zeros(0)
        self.held, self.n_held = [], 0
        self.mean_mps2 = float(x[: self.dc_window].mean()) if x.size else 0.0
        self._filter(x)

    def _filter(self, a: np.ndarray) -> None:
        if not a.size:
            return
        y, self.zi = self._sosfilt(self.sos, a - self.mean_mps2, zi=self.zi)
        pos = y > 0.0
        peaks = _run_maxima(y, pos)
        if self.run_max > -math.inf:
            if peaks.size and pos[0]:        # the open run continues into this chunk
                peaks[0] = max(peaks[0], self.run_max)
            else:                            # it ended at the chunk boundary
                self._add(np.array([self.run_max]))
        self.run_max = -math.inf
        if peaks.size and pos[-1]:           # the last run stays open
            self.run_max, peaks = float(peaks[-1]), peaks[:-1]
        self._add(peaks)

    def _add(self, peaks: np.ndarray) -> None:
        if not peaks.size:
            return
        m = float(peaks.max())
        if m > self.scale:
            self.sum6 = self.sum6 * (self.scale / m) ** 6 if self.scale > 0 else 0.0
            self.scale = m
        self.sum6 += float(np.sum((peaks / self.scale) ** 6))

    @property
    def dz_mps2(self) -> float:
        """D_z of the samples fed, m/s^2 (the open run counted as closed at the end)."""
        if self.mean_mps2 is None:
            self._release()
        if self.run_max > -math.inf:         # the open run counted as closed at the end
            return dose_from_peaks(np.array([self.run_max])) if self.scale == 0 else \
                self._closed_with(self.run_max)
        return DZ_FACTOR * self.scale * self.sum6 ** (1.0 / 6.0) if self.scale > 0 else 0.0

    def _closed_with(self, p: float) -> float:
        s6, sc = self.sum6, self.scale
        if p > sc:
            s6, sc = s6 * (sc / p) ** 6, p
        return DZ_FACTOR * sc * (s6 + (p / sc) ** 6) ** (1.0 / 6.0)


def iso2631_5_dz(seat_acc_mps2: np.ndarray, fs_hz: float) -> float:
    """ISO 2631-5:2018 acceleration dose D_z of a vertical seat-acceleration record.

    The mean of the record is removed, the rest goes through the causal seat-to-spine filter
    (:func:`spine_response`) and D_z = 1.07 (sum A_i^6)^(1/6) over its positive peaks between zero crossings.

    Parameters
    ----------
    seat_acc_mps2 : numpy.ndarray, 1-D
        Vertical seat acceleration, m/s^2, finite.
    fs_hz : float
        Sample rate, Hz (>= :data:`SPINE_MIN_FS_HZ`; resample a slower log first).

    Returns
    -------
    float
        D_z in m/s^2 over the record's duration t_m.
    """
    a = _check(seat_acc_mps2, "seat acceleration")
    d = SpineDose(fs_hz, dc_window=max(a.size, 1))
    d.feed(a)
    return d.dz_mps2


def daily_dose(dz_mps2: float, duration_s: float, daily_s: float = 8 * 3600) -> float:
    """ISO 2631-5:2018 Formula 4: the daily dose D_zd = D_z (t_d / t_m)^(1/6).

    Parameters
    ----------
    dz_mps2 : float
        D_z measured over `duration_s`, m/s^2 (>= 0).
    duration_s : float
        t_m, the measured duration, s (> 0).
    daily_s : float
        t_d, the daily exposure, s (> 0; default 8 h).

    Returns
    -------
    float
        D_zd in m/s^2.
    """
    _positive(duration_s, "duration_s")
    _positive(daily_s, "daily_s")
    if not (math.isfinite(dz_mps2) and dz_mps2 >= 0):
        raise ValueError(f"dz_mps2 must be finite and >= 0, got {dz_mps2!r}")
    return float(dz_mps2) * (float(daily_s) / float(duration_s)) ** (1.0 / 6.0)


def compressive_stress_MPa(dzd_mps2: float, sex: str = "male") -> float:  # noqa: N802
    """ISO 2631-5:2018 Annex C: the daily lumbar compressive stress S_d = m_z D_zd.

    The risk factor of a working life of such days: :func:`risk_factor_R`.

    Parameters
    ----------
    dzd_mps2 : float
        Daily dose D_zd, m/s^2.
    sex : {"male", "female"}
        m_z = 0.029 (male) or 0.025 (female) MPa per m/s^2.

    Returns
    -------
    float
        S_d in MPa.
    """
    mz = {"male": MZ_MALE_MPA_PER_MPS2, "female": MZ_FEMALE_MPA_PER_MPS2}.get(sex)
    if mz is None:
        raise ValueError(f"sex must be 'male' or 'female', got {sex!r}")
    return mz * float(dzd_mps2)


@dataclass(frozen=True)
class Career:
    """The working life Annex C's risk factor R is stated for (the daily exposure is the dose's own).

    The ranges are this tool's (the model needs S_u - S_stat > 0, which holds to well past age 100; ISO gives
    no range in the public sources): start age 15-65 years, 1-50 years of exposure, 1-366 days a year, and the
    last year of exposure begun before age 80.

    Attributes
    ----------
    start_age_y : float
        b, the age at which the exposure starts, years.
    years : int
        n, the number of years of exposure.
    days_per_year : float
        N, the days of exposure per year.
    """

    start_age_y: float = 20.0
    years: int = 40
    days_per_year: float = 240.0

    def __post_init__(self):
        checks = (("start_age_y", self.start_age_y, 15, 65), ("years", self.years, 1, 50),
                  ("days_per_year", self.days_per_year, 1, 366))
        for name, v, lo, hi in checks:
            if not (isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
                    and math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"{name} must be a number in [{lo}, {hi}], got {v!r}")
        if int(self.years) != self.years:
            raise ValueError(f"years must be a whole number in [1, 50], got {self.years!r}")
        if self.start_age_y + self.years - 1 >= 80:
            raise ValueError(f"start_age_y + years - 1 must be below 80 (the last year of exposure), got "
                             f"{self.start_age_y:g} + {self.years:g} - 1")

    def text(self) -> str:
        """E.g. ``"from age 20 for 40 years of 240 days"``."""
        return f"from age {self.start_age_y:g} for {self.years:g} years of {self.days_per_year:g} days"


#: The working life the summaries and the recommendation state R for: from age 20, 40 years of 240 days
#: (five days a week for 48 weeks); a stated assumption, not a figure of the standard.
DEFAULT_CAREER = Career()


def risk_factor_R(sd_MPa: float, sex: str = "male", career: Career = DEFAULT_CAREER) -> float:  # noqa: N802
    """ISO 2631-5:2018 Annex C, Formulae C.3/C.4: the risk factor R of a working life of days of dose S_d.

    R = [sum_{i=0}^{n-1} (S_d N^(1/6) / (S_u,i - S_stat))^6]^(1/6), S_u,i = 6.75 MPa - S_age (b + i),
    S_stat = m_z g: each year's stress relative to the strength the ageing spine has left, summed as fatigue
    damage (sixth power).  R is proportional to S_d.  The year index runs from b to b + n - 1, as in the
    source of the constants (module text).

    Parameters
    ----------
    sd_MPa : float
        S_d, the daily compressive stress (:func:`compressive_stress_MPa` of the daily dose), MPa (>= 0).
    sex : {"male", "female"}
        Selects S_age and m_z (male 0.052 MPa/year, 0.029; female 0.039, 0.025).
    career : Career
        b, n and N.

    Returns
    -------
    float
        R, dimensionless (Table C.2: 0.72 / 1.42 / 2.17 at 10 / 50 / 90 % male, 0.52 / 0.87 / 1.20 female).
    """
    sd = _nonneg(sd_MPa, "sd_MPa")
    if sex not in SU_AGE_SLOPE_MPA_PER_Y:
        raise ValueError(f"sex must be 'male' or 'female', got {sex!r}")
    mz = MZ_MALE_MPA_PER_MPS2 if sex == "male" else MZ_FEMALE_MPA_PER_MPS2
    ages_y = float(career.start_age_y) + np.arange(int(career.years), dtype=np.float64)
    margin_MPa = SU_INTERCEPT_MPA - SU_AGE_SLOPE_MPA_PER_Y[sex] * ages_y - mz * G_MPS2  # noqa: N806
    per_year = sd * float(career.days_per_year) ** (1.0 / 6.0) / margin_MPa
    return float(np.sum(per_year ** 6) ** (1.0 / 6.0))


def injury_probability(r: float, sex: str = "male") -> float:
    """ISO 2631-5:2018 Annex C, Formula C.5: the probability of lumbar injury P = 1 - exp(-(R/alpha)^beta).

    Parameters
    ----------
    r : float
        R (:func:`risk_factor_R`), >= 0.
    sex : {"male", "female"}
        (alpha, beta) = (1.613, 2.799) male, (0.959, 3.709) female (Table C.1).

    Returns
    -------
    float
        P in [0, 1].
    """
    rv = _nonneg(r, "r")
    if sex not in WEIBULL_ALPHA_BETA:
        raise ValueError(f"sex must be 'male' or 'female', got {sex!r}")
    alpha, beta = WEIBULL_ALPHA_BETA[sex]
    return float(-math.expm1(-((rv / alpha) ** beta)))


def _positive(x, name: str) -> float:
    if not (isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(x) and x > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {x!r}")
    return float(x)


def _nonneg(x, name: str) -> float:
    if not (isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(x) and x >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {x!r}")
    return float(x)


def governing(a_w_mps2: float, vdv_mps175: float, crest_factor: float, mtvv_mps2: float,
              duration_s: float) -> tuple[str, str]:
    """Which ISO 2631-1 evaluation governs a record: the basic a_w, or the VDV where shocks make the basic
    method under-rate them (crest factor > 9, §6.2.1; MTVV/a_w > 1.5 or VDV/(a_w T^1/4) > 1.75, §6.3.3).

    Parameters
    ----------
    a_w_mps2 : float
        Weighted RMS, m/s^2 (>= 0).
    vdv_mps175 : float
        VDV over the record, m/s^1.75 (>= 0).
    crest_factor : float
        Crest factor of the weighted acceleration, 1 (>= 0).
    mtvv_mps2 : float
        MTVV (1 s running RMS), m/s^2 (>= 0).
    duration_s : float
        T, the duration the a_w and VDV were measured over, s (> 0).

    Returns
    -------
    (metric, reason) : (str, str)
        ``"a_w"`` or ``"vdv"``, and one sentence naming each ratio exceeded with its value (or, for
        ``"a_w"``, all three ratios within their limits).
    """
    aw = _nonneg(a_w_mps2, "a_w_mps2")
    vdv = _nonneg(vdv_mps175, "vdv_mps175")
    cf = _nonneg(crest_factor, "crest_factor")
    mtvv = _nonneg(mtvv_mps2, "mtvv_mps2")
    t = _positive(duration_s, "duration_s")
    if aw == 0:
        return "a_w", "a_w = 0: no vibration, the ratios of ISO 2631-1 §6.3.3 are undefined"
    r_mtvv, r_vdv = mtvv / aw, vdv / (aw * t ** 0.25)
    over = []
    if cf > CREST_LIMIT:
        over.append(f"crest factor {cf:.3g} > {CREST_LIMIT:g} (ISO 2631-1 §6.2.1)")
    if r_mtvv > MTVV_RATIO_LIMIT:
        over.append(f"MTVV/a_w {r_mtvv:.3g} > {MTVV_RATIO_LIMIT:g} (ISO 2631-1 §6.3.3)")
    if r_vdv > VDV_RATIO_LIMIT:
        over.append(f"VDV/(a_w T^1/4) {r_vdv:.3g} > {VDV_RATIO_LIMIT:g} (ISO 2631-1 §6.3.3)")
    if over:
        return "vdv", "; ".join(over) + ": the basic RMS method under-rates the shocks, the VDV governs"
    return "a_w", (f"crest factor {cf:.3g} <= {CREST_LIMIT:g}, MTVV/a_w {r_mtvv:.3g} <= {MTVV_RATIO_LIMIT:g}, "
                   f"VDV/(a_w T^1/4) {r_vdv:.3g} <= {VDV_RATIO_LIMIT:g}: the basic RMS method (a_w) applies")


def exposure_hours(a_w_mps2: float, vdv_mps175: float, duration_s: float) -> dict:
    """Daily exposure, h, at which this vibration reaches the Directive 2002/44/EC whole-body values.

    A(8) = a_w sqrt(T / 8 h) (k = 1, vertical) reaches A after 8 h (A / a_w)^2; VDV(T) = VDV_meas
    (T / T_meas)^(1/4) reaches V after T_meas (V / VDV_meas)^4.

    Parameters
    ----------
    a_w_mps2 : float
        Weighted RMS, m/s^2 (>= 0).
    vdv_mps175 : float
        VDV accumulated over `duration_s`, m/s^1.75 (>= 0).
    duration_s : float
        T_meas, s (> 0).

    Returns
    -------
    dict
        ``hours_to_action_a8_h`` (A(8) = 0.5 m/s^2), ``hours_to_limit_a8_h`` (1.15 m/s^2),
        ``hours_to_action_vdv_h`` (VDV = 9.1 m/s^1.75), ``hours_to_limit_vdv_h`` (21 m/s^1.75), in h;
        ``math.inf`` where the value is never reached (zero vibration).
    """
    aw = _nonneg(a_w_mps2, "a_w_mps2")
    vdv = _nonneg(vdv_mps175, "vdv_mps175")
    t = _positive(duration_s, "duration_s")

    def a8(value):
        return 8.0 * (value / aw) ** 2 if aw > 0 else math.inf

    def vd(value):
        return t * (value / vdv) ** 4 / 3600.0 if vdv > 0 else math.inf
    return {"hours_to_action_a8_h": a8(EU_ACTION_A8_MPS2), "hours_to_limit_a8_h": a8(EU_LIMIT_A8_MPS2),
            "hours_to_action_vdv_h": vd(EU_ACTION_VDV_MPS175), "hours_to_limit_vdv_h": vd(EU_LIMIT_VDV_MPS175)}
