"""One-pass summary of a log: all ride-comfort metrics in bounded memory.

:func:`summarize_log` takes what :func:`seat_toolkit.logs.open_log` returned (a plant CSV or ``.npy``, an LCM
eventlog carrying the plant state: streamed chunk by chunk; a field log: whole) and returns a :class:`Summary`;
:func:`summarize` opens the file and calls it.  The metrics are those of :mod:`seat_toolkit.analysis.iso2631` and
:mod:`seat_toolkit.analysis.spectral`, fed through their streaming accumulators, so a 1-hour 1 kHz log costs one
chunk of memory, not the whole record.  The standards' decision rules (:mod:`seat_toolkit.analysis.exposure`:
the governing ISO 2631-1 metric, the ISO 2631-5:2018 dose, the hours to the 2002/44/EC values) are part of it;
a streamed log's ISO 2631-5 dose removes the mean of its first
:data:`seat_toolkit.analysis.exposure.DC_WINDOW_SAMPLES` samples (65.5 s at 1 kHz; a shorter record: all of it,
as :func:`seat_toolkit.analysis.exposure.iso2631_5_dz` does), a record in memory the mean of all of it.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from seat_toolkit import logs
from seat_toolkit.analysis import exposure, iso2631, spectral
from seat_toolkit.constants import PSD_BAND_HZ

__all__ = ["Summary", "summarize", "summarize_log", "summarize_columns", "label_for", "end_stops_of", "PSD_BAND_HZ", "MIN_DURATION_S",
           "reduction_pct", "REDUCTION_CONVENTION"]

#: Shortest record summarised: one MTVV window (1 s running RMS, ISO 2631-1 6.3.3).
MIN_DURATION_S = 1.0
#: Field logs below this rate are resampled up to it (integer factor) before weighting: the digital Wk
#: filter stays within 1.4 % of the analog definition up to 80 Hz at 1 kHz (see iso2631.min_fs_hz).
RESAMPLE_TO_HZ = 1000.0
#: Relative rate error ignored when choosing the resampling factor (float64 rounding of large time stamps).
RATE_REL_TOL = 1e-5
#: The one sign convention of every reduction the package prints (compare, report).
REDUCTION_CONVENTION = ("reduction = 100 (baseline - x) / baseline in %: positive = lower than the baseline "
                        "(the paper's reductions), negative = higher")


def reduction_pct(value: float, base: float) -> float:
    """Percentage reduction of `value` relative to `base` (see :data:`REDUCTION_CONVENTION`).

    Parameters
    ----------
    value, base : float
        The same metric, in the same unit, for a log and for the baseline.

    Returns
    -------
    float
        ``100 (base - value) / base`` in %, NaN when `base` is 0 or not finite.
    """
    return 100.0 * (base - value) / base if base and math.isfinite(base) else math.nan


@dataclass
class Summary:
    """Ride-comfort metrics of one log (seat acceleration, and the cab floor for the SEAT factor).

    Units are in the field names: ``_mps2`` m/s^2, ``_mps175`` m/s^1.75, ``_m2ps3`` (m/s^2)^2/Hz.
    """

    label: str
    path: str
    fs_hz: float
    duration_s: float
    n_samples: int
    weighting: str
    a_w_mps2: float            # ISO 2631-1 overall weighted RMS (Wk by default)
    rms_mps2: float            # unweighted RMS: the paper's Eq. (17) as printed
    vdv_mps175: float
    mtvv_mps2: float
    crest_factor: float
    psd_peak_hz: float         # max of the seat-acceleration PSD in PSD_BAND_HZ
    psd_peak_m2ps3: float
    psd_resolution_hz: float
    comfort: str               # ISO 2631-1 Annex C wording
    exposure_hours: float
    a8_mps2: float             # EU 2002/44/EC A(8) for `exposure_hours` of this vibration
    a8_status: str
    floor_a_w_mps2: float
    seat_factor: float         # ISO 10326-1 SEAT = a_w(seat) / a_w(floor)
    # the standards' decision rules (seat_toolkit.analysis.exposure)
    governing_metric: str = ""          # "a_w" or "vdv" (ISO 2631-1 §6.2.1 / §6.3.3)
    governing_reason: str = ""          # which ratio exceeded, with its value
    iso2631_5_dz_mps2: float = math.nan     # ISO 2631-5:2018 acceleration dose D_z over duration_s
    iso2631_5_dzd_mps2: float = math.nan    # its daily dose D_zd for exposure_hours
    iso2631_5_sd_male_MPa: float = math.nan  # Annex C S_d = 0.029 MPa/(m/s^2) * D_zd (male)
    # Annex C: the risk factor R of a working life (iso2631_5_career) of such days, and its injury probability
    iso2631_5_risk_R_male: float = math.nan
    iso2631_5_risk_R_female: float = math.nan
    iso2631_5_injury_p_male: float = math.nan    # 0-1 (Formula C.5); no limit: Table C.2 gives R at 10/50/90 %
    iso2631_5_injury_p_female: float = math.nan
    iso2631_5_career: str = ""               # e.g. "from age 20 for 40 years of 240 days" (exposure.Career)
    hours_to_action_a8_h: float = math.nan   # 2002/44/EC: daily hours to A(8) = 0.5 m/s^2 (null: never)
    hours_to_limit_a8_h: float = math.nan    # ... to A(8) = 1.15 m/s^2
    hours_to_action_vdv_h: float = math.nan  # ... to VDV = 9.1 m/s^1.75
    hours_to_limit_vdv_h: float = math.nan   # ... to VDV = 21 m/s^1.75
    source: str = ""           # which columns/channels of the log were used
    notes: list = field(default_factory=list)
    # the plant's seat end stops, from the run's meta.json (None: no meta data, or a plant without the count)
    end_stop_impacts: int | None = None         # entries into the end-stop buffers
    end_stop_peak_force_N: float | None = None  # largest buffer force, N
    end_stops_enabled: bool | None = None
    # kept only when asked (report): not part of the JSON summary
    psd_f_hz: np.ndarray | None = field(default=None, repr=False)
    psd_pxx: np.ndarray | None = field(default=None, repr=False)
    t_s: np.ndarray | None = field(default=None, repr=False)
    seat_acc_mps2: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """JSON-ready dict of the scalar metrics."""
        d = asdict(self)
        for k in ("psd_f_hz", "psd_pxx", "t_s", "seat_acc_mps2"):
            d.pop(k)
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}


def end_stops_of(meta: dict) -> tuple:
    """The seat end-stop figures of a plant run's meta data.

    Parameters
    ----------
    meta : dict
        The run's ``meta.json`` (:func:`analysis.logs.read_meta`).

    Returns
    -------
    (enabled, impacts, peak_force_N) : (bool | None, int | None, float | None)
        Whether the plant had end stops, the number of entries into the buffers and the largest buffer
        force in N; ``None`` each when the meta data do not say.
    """
    st = meta.get("end_stops") if isinstance(meta, dict) else None
    if not isinstance(st, dict):
        return None, None, None
    en = st.get("enabled") if isinstance(st.get("enabled"), bool) else None
    n = st.get("impacts")
    f = st.get("peak_force_N")
    return (en, int(n) if isinstance(n, (int, float)) and not isinstance(n, bool) else None,
            float(f) if isinstance(f, (int, float)) and not isinstance(f, bool) else None)


def label_for(path, meta: dict | None = None) -> str:
    """A short label for a log: the seat configuration from its meta data if any, else the file stem.

    Parameters
    ----------
    path : path-like
        The log.
    meta : dict, optional
        Its meta data (``label``, or ``seat`` and ``controller``).

    Returns
    -------
    str
        E.g. ``"sas (firmware)"``, ``"ps"`` or the stem of `path`.
    """
    meta = meta or {}
    for key in ("label", "seat"):
        v = meta.get(key) if isinstance(meta.get(key), str) else None
        if v:
            ctl = meta.get("controller")
            return f"{v} ({ctl})" if isinstance(ctl, str) and key == "seat" and v.startswith("sas") else v
    return Path(path).stem


class _Summariser:
    def __init__(self, fs_hz: float, weighting: str, resolution_hz: float, keep_series: bool,
                 dc_window: int = exposure.DC_WINDOW_SAMPLES):
        self.fs_hz = fs_hz
        self.weighting = weighting
        self.seat = iso2631.WeightedStats(fs_hz, weighting)
        self.floor = iso2631.WeightedStats(fs_hz, weighting, a_w_only=True)  # the SEAT factor needs a_w only
        self.has_floor = True
        self.welch = spectral.WelchAccumulator(fs_hz, resolution_hz)
        # ISO 2631-5 spine filter: needs >= 500 Hz (field logs are resampled to 1 kHz before this)
        # (the mean removed before it: of the first dc_window samples; a record in memory: of all of it)
        self.spine = exposure.SpineDose(fs_hz, dc_window) if fs_hz >= exposure.SPINE_MIN_FS_HZ else None
        self.keep_series = keep_series
        self.t_parts: list[np.ndarray] = []
        self.a_parts: list[np.ndarray] = []
        self.t0 = None
        self.t1 = None

    def feed(self, chunk: dict) -> None:
        """Add one chunk: ``t_s`` (s), ``seat_acc_mps2`` and perhaps ``cab_floor_acc_mps2`` (m/s^2)."""
        seat = chunk["seat_acc_mps2"]
        self.seat.feed(seat)
        if "cab_floor_acc_mps2" in chunk:
            self.floor.feed(chunk["cab_floor_acc_mps2"])
        else:
            self.has_floor = False
        self.welch.feed(seat)
        if self.spine is not None:
            self.spine.feed(seat)
        t = chunk["t_s"]
        if self.t0 is None:
            self.t0 = float(t[0])
        self.t1 = float(t[-1])
        if self.keep_series:
            self.t_parts.append(t.astype(np.float64))
            self.a_parts.append(seat.astype(np.float32))

    def result(self, path, label: str, hours: float, keep_psd: bool, source: str = "",
               career: exposure.Career = exposure.DEFAULT_CAREER) -> Summary:
        """The :class:`Summary` of the chunks fed (A(8) for `hours` h/day, ISO 2631-5 R for `career`);
        LogError if under 1 s."""
        notes = []
        dur = self.seat.n / self.fs_hz
        if dur < MIN_DURATION_S:
            raise logs.LogError(path, f"record is {dur:.6g} s long ({self.seat.n} samples at {self.fs_hz:g} Hz); "
                                      f"at least {MIN_DURATION_S:g} s are needed (one MTVV window)")
        if self.welch.n_segments:
            f, pxx = self.welch.result()
            fp, pp = spectral.peak(f, pxx, PSD_BAND_HZ)
        else:                 # a short record still has a_w & co.; the PSD needs >= 1/resolution seconds
            f = pxx = None
            fp = pp = math.nan
            notes.append(f"record shorter than one {self.welch.nperseg / self.fs_hz:g} s PSD segment: no PSD "
                         f"(choose a coarser --resolution)")
        aw = self.seat.a_w
        a8 = iso2631.daily_exposure_A8(aw, hours)
        floor = self.floor.a_w if self.has_floor else math.nan
        gov, why = exposure.governing(aw, self.seat.vdv, self.seat.crest_factor, self.seat.mtvv, dur)
        s = Summary(
            label=label, path=str(path), fs_hz=self.fs_hz, duration_s=dur, n_samples=self.seat.n,
            weighting=self.weighting, a_w_mps2=aw, rms_mps2=self.seat.rms, vdv_mps175=self.seat.vdv,
            mtvv_mps2=self.seat.mtvv, crest_factor=self.seat.crest_factor, psd_peak_hz=fp,
            psd_peak_m2ps3=pp, psd_resolution_hz=self.welch.fs_hz / self.welch.nperseg,
            comfort=iso2631.comfort_reaction(aw), exposure_hours=hours, a8_mps2=a8.a8_mps2,
            a8_status=a8.status, floor_a_w_mps2=floor,
            seat_factor=(aw / floor) if floor > 0 else math.nan, source=source, notes=notes,
            governing_metric=gov, governing_reason=why, **exposure.exposure_hours(aw, self.seat.vdv, dur),
            **self._dose(dur, hours, notes, career))
        if keep_psd:
            s.psd_f_hz, s.psd_pxx = f, pxx
        if self.keep_series:
            s.t_s = np.concatenate(self.t_parts)
            s.seat_acc_mps2 = np.concatenate(self.a_parts)
        return s


    def _dose(self, dur_s: float, hours: float, notes: list, career: exposure.Career) -> dict:
        """The ISO 2631-5:2018 fields of the summary (NaN with a note below the spine filter's rate)."""
        if self.spine is None:
            notes.append(f"sample rate {self.fs_hz:g} Hz below {exposure.SPINE_MIN_FS_HZ:g} Hz: no ISO 2631-5 dose")
            return {}
        dz = self.spine.dz_mps2
        dzd = exposure.daily_dose(dz, dur_s, hours * 3600.0)
        out = {"iso2631_5_dz_mps2": dz, "iso2631_5_dzd_mps2": dzd,
               "iso2631_5_sd_male_MPa": exposure.compressive_stress_MPa(dzd, "male"),
               "iso2631_5_career": career.text()}
        for sex in ("male", "female"):
            r = exposure.risk_factor_R(exposure.compressive_stress_MPa(dzd, sex), sex, career)
            out[f"iso2631_5_risk_R_{sex}"] = r
            out[f"iso2631_5_injury_p_{sex}"] = exposure.injury_probability(r, sex)
        return out


def _wrap(path, fn, *a, **kw):
    """Run fn, turning ValueError from the metric code into a LogError naming the file."""
    try:
        return fn(*a, **kw)
    except logs.LogError:
        raise
    except ValueError as e:
        raise logs.LogError(path, str(e)) from None


def _resampled(cols: dict, fs_hz: float):
    """Columns resampled by an integer factor up to >= :data:`RESAMPLE_TO_HZ` (scipy.signal.resample_poly,
    band-limited interpolation); unchanged at or above it.  Returns ``(cols, fs_hz, factor)``.

    Not :func:`seat_toolkit.seat_bench.floor_log.resample_to_grid` (the plant's exact 1 kHz grid): the weighting
    needs a rate of at least 1 kHz, not exactly 1 kHz, and an integer up-factor takes every logged rate with its
    time base exact, where the grid resampler refuses (or rounds to 1 ppm) a rate with no small ratio to 1000 Hz."""
    # The rate comes from time stamps parsed to float64: epoch stamps (t ~ 1.7e9 s, spacing 2.4e-7 s) put
    # up to ~1e-6 relative error on a 1 kHz log's rate; such a log is at RESAMPLE_TO_HZ, not below it.
    factor = int(math.ceil(RESAMPLE_TO_HZ / fs_hz * (1 - RATE_REL_TOL)))
    if factor <= 1:
        return cols, fs_hz, 1
    from scipy import signal

    out = {k: signal.resample_poly(np.asarray(v, dtype=float), factor, 1) for k, v in cols.items() if k != "t_s"}
    n = next(iter(out.values())).size
    out["t_s"] = float(cols["t_s"][0]) + np.arange(n) / (fs_hz * factor)
    return out, fs_hz * factor, factor


def _mean_removed(cols: dict) -> tuple:
    """``(columns, {name: mean})``: the acceleration columns (``*_mps2``, m/s^2) less their means, the rest as
    they are."""
    means = {k: float(np.mean(v)) for k, v in cols.items() if k.endswith("_mps2")}
    return {k: (v - means[k] if k in means else v) for k, v in cols.items()}, means


def summarize_columns(cols: dict, fs_hz: float, path="<array>", label=None, weighting="Wk",
                      resolution_hz=0.1, hours=8.0, keep_psd=False, keep_series=False, source: str = "",
                      resample: bool = False, career: exposure.Career = exposure.DEFAULT_CAREER) -> Summary:
    """Summary of in-memory columns.

    Parameters
    ----------
    cols : mapping
        ``t_s`` (s), ``seat_acc_mps2`` (m/s^2) and optionally ``cab_floor_acc_mps2`` (m/s^2).
    fs_hz : float
        Sample rate in Hz.
    resample : bool
        Field logs: refuse rates below ``logs.MIN_FIELD_FS_HZ``, remove each acceleration's mean (noted in the
        summary: a DC-coupled sensor logs 1 g or an offset, which a causal weighting started at rest would turn
        into a start transient and the unweighted RMS would count; the weightings' band-limiting passes no DC,
        so a vibration's figures do not change) and resample rates below :data:`RESAMPLE_TO_HZ` up to it
        (noted).
    career : seat_toolkit.analysis.exposure.Career
        The working life ISO 2631-5's risk factor R is stated for (default: from age 20, 40 years of 240 days).
    """
    def run():
        c = {k: np.asarray(cols[k], dtype=float) for k in ("t_s", "seat_acc_mps2", "cab_floor_acc_mps2")
             if k in cols}
        fs, notes = fs_hz, []
        if resample:
            if not fs_hz >= logs.MIN_FIELD_FS_HZ:
                raise logs.LogError(path, f"sample rate {fs_hz:.6g} Hz too low (allowed >= {logs.MIN_FIELD_FS_HZ:g} "
                                          f"Hz: the {weighting} weighting spans up to 80 Hz)")
            c, means = _mean_removed(c)
            notes.append("mean removed before weighting: " + ", ".join(
                f"{'floor' if 'floor' in k else 'seat'} {m:.4g} m/s^2" for k, m in means.items()))
            c, fs, factor = _resampled(c, fs_hz)
            if factor > 1:
                notes.append(f"resampled {fs_hz:.6g} Hz x {factor} = {fs:.6g} Hz (scipy resample_poly) before "
                             f"weighting")
        n_logged = len(c["t_s"]) if fs == fs_hz else len(np.asarray(cols["t_s"]))
        s = _Summariser(fs, weighting, resolution_hz, keep_series, dc_window=max(len(c["seat_acc_mps2"]), 1))
        s.feed(c)
        out = s.result(path, label or label_for(path, getattr(cols, "meta", None)), hours, keep_psd, source,
                       career)
        out.notes[:0] = notes
        out.fs_hz, out.n_samples = fs_hz, n_logged           # as logged (the note says what was resampled)
        return out
    return _wrap(path, run)


def summarize_log(log: logs.Log, weighting: str = "Wk", resolution_hz: float = 0.1, hours: float = 8.0,
                  keep_psd: bool = False, keep_series: bool = False, label: str | None = None,
                  career: exposure.Career = exposure.DEFAULT_CAREER) -> Summary:
    """Summarise an opened log (:func:`seat_toolkit.logs.open_log`): its chunks go through the streaming
    accumulators (bounded memory); a field log (read whole) through :func:`summarize_columns` with resampling.

    Parameters
    ----------
    log : seat_toolkit.logs.Log
        The opened log: columns ``t_s`` (s), ``seat_acc_mps2`` and perhaps ``cab_floor_acc_mps2`` (m/s^2), its
        rate (Hz) and meta data (label, end stops, run status).
    weighting : {"Wk", "Wd", "Wf"}
        Weighting of the seat (and floor) acceleration; Wk for the vertical seat axis.
    resolution_hz : float
        PSD resolution in Hz.
    hours : float
        Daily exposure duration for A(8) and the ISO 2631-5 daily dose, h.
    career : seat_toolkit.analysis.exposure.Career
        The working life of ISO 2631-5's risk factor R.
    keep_psd, keep_series : bool
        Keep the PSD / the seat-acceleration time series in the result (for plots).
    label : str, optional
        Default: from the meta data (:func:`label_for`), for field logs the file stem.

    Raises
    ------
    seat_toolkit.logs.LogError
        A bad row of the log, record shorter than 1 s, sample rate too low for the weighting.
    """
    path = log.path
    if log.field:
        return summarize_columns(log.columns(), log.fs_hz, path, label or Path(path).stem, weighting=weighting,
                                 resolution_hz=resolution_hz, hours=hours, keep_psd=keep_psd,
                                 keep_series=keep_series, source=log.source, resample=True, career=career)
    meta = log.meta

    def run():
        s = _Summariser(log.fs_hz, weighting, resolution_hz, keep_series)
        for chunk in log.chunks():
            s.feed(chunk)
        out = s.result(path, label or label_for(path, meta), hours, keep_psd, log.source, career)
        out.end_stops_enabled, out.end_stop_impacts, out.end_stop_peak_force_N = end_stops_of(meta)
        status = meta.get("status")
        if isinstance(status, str) and status != "ok":      # e.g. a diverged plant run's partial CSV
            out.notes.insert(0, f"plant run status {status!r}" + (f": {meta['divergence']}"
                                                                 if meta.get("divergence") else ""))
        return out
    try:
        return _wrap(path, run)
    finally:
        log.close()


def summarize(path, weighting: str = "Wk", resolution_hz: float = 0.1, hours: float = 8.0,
              keep_psd: bool = False, keep_series: bool = False, label: str | None = None,
              time_col: str | None = None, acc_col: str | None = None, floor_col: str | None = None,
              career: exposure.Career = exposure.DEFAULT_CAREER) -> Summary:
    """Summarise one log file: a plant CSV, ``.npy`` or LCM eventlog (streamed), or a field log (any CSV with
    named columns, ASAM MDF4): :func:`summarize_log` of :func:`seat_toolkit.logs.open_log`.

    Parameters
    ----------
    path : path-like
    weighting, resolution_hz, hours, keep_psd, keep_series, label, career
        As :func:`summarize_log`.
    time_col, acc_col, floor_col : str, optional
        Field logs: the time column in s (CSV only), the seat vertical acceleration and the cab-floor
        acceleration in m/s^2 (CSV columns or MDF channels).  A CSV without the plant's columns needs
        `time_col` and `acc_col`; the rate must be uniform and >= 160 Hz (below 1 kHz it is resampled).

    Raises
    ------
    seat_toolkit.logs.LogError
        Bad input (see :mod:`seat_toolkit.logs`), record shorter than 1 s, too short for the PSD
        resolution, sample rate too low or contradicting the meta file.
    """
    log = logs.open_log(path, logs.SUMMARY_COLUMNS, time_col=time_col, acc_col=acc_col, floor_col=floor_col)
    return summarize_log(log, weighting=weighting, resolution_hz=resolution_hz, hours=hours, keep_psd=keep_psd,
                         keep_series=keep_series, label=label, career=career)
