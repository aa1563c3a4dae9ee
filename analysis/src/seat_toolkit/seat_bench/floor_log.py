"""A measured floor log as the plant's floor file: read (any log ``seat-analysis`` reads), checked, its mean
removed, resampled to 1 kHz, written as ``t_s,floor_acc_mps2``.

The mean: a vibrating cab floor has none (its velocity stays bounded), so a mean in the log is the sensor's (the
1 g of a DC-coupled accelerometer, an offset); driven into the seat as floor acceleration it would act as a
change of gravity (the seat would sag by m·mean/k).  It is removed and reported (``mean_removed_mps2``).

Anti-alias method: :func:`scipy.signal.resample_poly` with the rational factor up/down = 1000 Hz / fs (exact for
rates that are a ratio of integers up to 1000), whose FIR is scipy's default: a Kaiser-windowed sinc
(``window=("kaiser", 5.0)``, 20·max(up, down) + 1 taps) cut at the lower of the two Nyquist frequencies (the
ratio is the nearest fraction with a denominator up to 1000: the time base is then off by at most 1 ppm, a rate
with no such fraction is refused); the
ends padded by the line through the end samples (``padtype="line"``) so that a non-zero mean does not ring.
A log at 1 kHz (within the readers' 1 % step tolerance) is only re-gridded. A downsampled log (fs > 1 kHz)
loses nothing below 500 Hz; an upsampled one carries no content above its own Nyquist frequency (>= 80 Hz,
the upper end of the Wk weighting, since the readers refuse rates below 160 Hz).
"""
from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
from scipy import signal

from seat_toolkit import files, logs
from seat_toolkit.logs import csv_text
from seat_toolkit.logs.validate import MIN_FIELD_FS_HZ

__all__ = ["BenchError", "FLOOR_FS_HZ", "MIN_LOG_S", "read_floor_log", "resample_to_grid", "write_floor_file",
           "prepare_floor_log"]

#: the plant's floor-file rate, Hz (the 1 ms grid)
FLOOR_FS_HZ = 1000.0
#: shortest floor log accepted, s: five periods of the 0.5 Hz low end of the transmissibility band and
#: several time constants of the Wk band-limiting high-pass (0.4 Hz)
MIN_LOG_S = 10.0
#: the plant-record column holding the floor and the floor file's column
PLANT_FLOOR_COL = "cab_floor_acc_mps2"
FILE_FLOOR_COL = "floor_acc_mps2"


class BenchError(ValueError):
    """Bad input to the bench; ``str(err)`` is one line naming the source (file, option or field) and the range."""


def _field_columns(path: Path, time_col: str | None, floor_col: str | None) -> tuple:
    """(time column, floor column) of a CSV with a header, from the options or the header's names."""
    with open(path, "rb") as fh:
        names = csv_text.read_header(path, fh).names
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise BenchError(f"{path}: column(s) {', '.join(dup)} occur more than once in the header; ambiguous")
    if floor_col is None:
        found = [c for c in (FILE_FLOOR_COL, PLANT_FLOOR_COL) if c in names]
        if len(found) != 1:
            raise BenchError(f"{path}: " + ("no floor column" if not found else "both floor_acc_mps2 and "
                             "cab_floor_acc_mps2 (ambiguous)") + f"; name it with --floor-col (columns: "
                             f"{', '.join(names)})")
        floor_col = found[0]
    return time_col or "t_s", floor_col


def read_floor_log(path, time_col: str | None = None, floor_col: str | None = None) -> tuple:
    """The floor acceleration of a log: ``(t_s, floor_acc_mps2, fs_hz)``.

    Parameters
    ----------
    path : path-like
        A CSV with a header (field log: time in s, the floor in m/s^2), an ASAM MDF4 file, the plant's record
        (CSV, ``.npy`` or LCM eventlog; its ``cab_floor_acc_mps2``) or a floor file (``t_s, floor_acc_mps2``).
    time_col : str, optional
        CSV: the time column, s (default ``t_s``).
    floor_col : str, optional
        CSV/MDF: the floor-acceleration column/channel, m/s^2 (default ``floor_acc_mps2`` or
        ``cab_floor_acc_mps2``, whichever the file has).

    Raises
    ------
    BenchError
        One line: unreadable, a missing/ambiguous column, NaN/inf, non-uniform sampling (a gap), slower than
        160 Hz, shorter than :data:`MIN_LOG_S`.
    """
    p = Path(path)
    try:
        fmt = logs.sniff_format(p)
        if fmt == "plant_npy" or (p.suffix == ".npy" and fmt != "mdf"):
            if time_col:
                raise BenchError(f"{p}: --time-col applies to CSV logs (a .npy floor is read by its field t_s)")
            t, x, fs = _read_npy(p, floor_col)
        elif fmt in ("lcm", "candump"):
            if time_col or floor_col:
                raise BenchError(f"{p}: --time-col/--floor-col apply to CSV and MDF logs")
            with logs.open_log(p, ("t_s", PLANT_FLOOR_COL)) as log:
                cols, fs = log.columns(), log.fs_hz
            t, x = cols["t_s"], cols[PLANT_FLOOR_COL]
        elif fmt == "mdf":
            if time_col:
                raise BenchError(f"{p}: --time-col applies to CSV logs (an MDF channel's time is its master)")
            with logs.open_log(p, acc_col=floor_col or PLANT_FLOOR_COL) as log:
                cols, fs = log.columns(), log.fs_hz
            t, x = cols["t_s"], cols["seat_acc_mps2"]
        else:
            tc, fc = _field_columns(p, time_col, floor_col)
            with logs.open_log(p, time_col=tc, acc_col=fc) as log:   # the floor read as the log's one channel
                cols, fs = log.columns(), log.fs_hz
            t, x = cols["t_s"], cols["seat_acc_mps2"]
    except logs.LogError as e:
        raise BenchError(str(e)) from None
    return _checked(p, np.asarray(t, dtype=np.float64), np.asarray(x, dtype=np.float64), float(fs))


def _read_npy(p: Path, floor_col: str | None = None) -> tuple:
    """A ``.npy`` floor: the plant's record, read by the toolkit's plant-record reader
    (:func:`seat_toolkit.logs.read_plant_csv`: every column the plant writes there, the floor column read and
    validated), when the floor field is a record column (`floor_col`, else ``cab_floor_acc_mps2``); else a floor
    file as a structured array (``t_s`` and the field `floor_col`, else ``floor_acc_mps2``)."""
    try:
        arr = np.load(p, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError) as e:
        raise BenchError(f"{p}: not a readable .npy file ({type(e).__name__})") from None
    names = arr.dtype.names or ()
    floor = [c for c in ((floor_col,) if floor_col else (FILE_FLOOR_COL, PLANT_FLOOR_COL)) if c in names]
    if arr.ndim != 1 or "t_s" not in names or len(floor) != 1:
        want = floor_col or "one of floor_acc_mps2, cab_floor_acc_mps2"
        raise BenchError(f"{p}: a .npy floor is a 1-D structured array with t_s and {want} "
                         f"(fields: {', '.join(names) or 'none'})")
    if floor[0] != FILE_FLOOR_COL and floor[0] in logs.PLANT_COLUMNS:    # the plant's record
        del arr
        rec = logs.read_plant_csv(p, columns=[floor[0]], contiguous=True, with_meta=False)
        return rec["t_s"], rec[floor[0]], rec.fs_hz
    return _floor_file_npy(p, np.asarray(arr["t_s"], dtype=np.float64), np.asarray(arr[floor[0]], dtype=np.float64))


def _floor_file_npy(p: Path, t: np.ndarray, x: np.ndarray) -> tuple:
    """``(t, x, fs_hz)`` of a floor file given as a ``.npy`` (not a plant record): finite, 2 samples or more, a
    uniform step within 1 %."""
    bad = ~(np.isfinite(t) & np.isfinite(x))
    if bad.any():
        raise BenchError(f"{p}: row {int(np.flatnonzero(bad)[0])}: NaN or inf; finite values needed")
    if t.size < 2:
        raise BenchError(f"{p}: {t.size} sample(s); at least {MIN_LOG_S:g} s needed")
    dt = np.diff(t)
    step = float(np.median(dt))
    off = np.abs(dt - step) > 0.01 * step
    if step <= 0 or off.any():
        i = int(np.flatnonzero(off)[0]) + 1 if off.any() else 1
        raise BenchError(f"{p}: non-uniform sampling (a gap) at row {i}; a uniform step within 1 % needed")
    return t, x, 1.0 / step


def _checked(p: Path, t: np.ndarray, x: np.ndarray, fs: float) -> tuple:
    """The rate and length rules of the bench on a read log."""
    if not math.isfinite(fs) or fs < MIN_FIELD_FS_HZ:
        raise BenchError(f"{p}: sample rate {fs:.6g} Hz; at least {MIN_FIELD_FS_HZ:g} Hz needed")
    dur = float(t[-1] - t[0]) if t.size else 0.0
    if dur < MIN_LOG_S:
        raise BenchError(f"{p}: {dur:.6g} s long; at least {MIN_LOG_S:g} s needed")
    if not np.all(np.isfinite(x)):
        raise BenchError(f"{p}: sample {int(np.flatnonzero(~np.isfinite(x))[0])}: NaN or inf; finite values needed")
    return t, x, fs


def resample_to_grid(x: np.ndarray, fs_hz: float, out_fs_hz: float = FLOOR_FS_HZ) -> np.ndarray:
    """`x` sampled at `fs_hz` resampled to `out_fs_hz` (:func:`scipy.signal.resample_poly`, see the module).

    Not :func:`seat_toolkit.analysis.summary._resampled` (an integer up-factor to at least 1 kHz, for the
    weighting): the plant reads its floor sample by sample on a fixed 1 ms grid, so the rate must become exactly
    `out_fs_hz`, down as well as up.

    Parameters
    ----------
    x : ndarray
        Samples, any unit.
    fs_hz, out_fs_hz : float
        Input and output rates, Hz.

    Returns
    -------
    ndarray
        The samples at `out_fs_hz`, ``ceil(len(x)·up/down)`` of them.

    Raises
    ------
    BenchError
        The ratio is not within 1e-6 of a fraction with a denominator up to 1000.
    """
    ratio = Fraction(out_fs_hz / fs_hz).limit_denominator(1000)
    if abs(float(ratio) * fs_hz - out_fs_hz) > 1e-6 * out_fs_hz:
        raise BenchError(f"sample rate {fs_hz:.9g} Hz: {out_fs_hz:g}/rate is not a ratio of integers up to 1000; "
                         "resample the log to a rate such as 200, 256, 400, 500, 512, 1000, 2000 or 2048 Hz")
    if ratio == 1:
        return np.array(x, dtype=np.float64)
    return signal.resample_poly(np.asarray(x, dtype=np.float64), ratio.numerator, ratio.denominator,
                                window=("kaiser", 5.0), padtype="line")


def write_floor_file(path, acc_mps2: np.ndarray, fs_hz: float = FLOOR_FS_HZ) -> Path:
    """Write the plant's floor file: CSV ``t_s,floor_acc_mps2`` on the grid k/fs from 0 (temp name + rename;
    a link or a non-regular file at `path` is refused).

    Parameters
    ----------
    path : path-like
        The target ``.csv``.
    acc_mps2 : ndarray
        The floor acceleration, m/s^2, at `fs_hz`.
    fs_hz : float
        The rate, Hz (the plant's grid: 1000).
    """
    p = Path(path)
    why = files.refusal(p)
    if why:
        raise BenchError(f"{p}: {why}")
    t = np.arange(acc_mps2.size, dtype=np.float64) / fs_hz

    def write(tmp: Path) -> None:
        with open(tmp, "w") as f:
            f.write("t_s,floor_acc_mps2\n")
            np.savetxt(f, np.column_stack([t, acc_mps2]), fmt="%.17g", delimiter=",")

    files.write_with(p, write, mode=None)
    return p


def prepare_floor_log(path, out_path, time_col: str | None = None, floor_col: str | None = None) -> dict:
    """Read a floor log, resample it to 1 kHz and write it as the plant's floor file `out_path`.

    Returns
    -------
    dict
        ``source`` (the log), ``fs_in_hz``, ``duration_s`` (of the written file), ``n`` (samples written),
        ``mean_removed_mps2`` (the log's mean floor acceleration, m/s^2, removed before resampling).
    """
    t, x, fs = read_floor_log(path, time_col, floor_col)
    mean_mps2 = float(np.mean(x))
    y = resample_to_grid(x - mean_mps2, fs)
    write_floor_file(out_path, y)
    return {"source": str(path), "fs_in_hz": fs, "duration_s": (y.size - 1) / FLOOR_FS_HZ, "n": int(y.size),
            "mean_removed_mps2": mean_mps2}
