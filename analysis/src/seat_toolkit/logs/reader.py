"""The one entry to the log formats: :func:`sniff_format` recognises a log by its content and
:func:`open_log` dispatches to the format's module and returns a :class:`~seat_toolkit.logs.record.Log`
(its columns, rate and metadata from one reading), like python-can's ``LogReader``.

Plant records (:func:`read_plant_csv`, :func:`iter_plant_csv`) are the CSV or the ``.npy``; field logs a CSV
with named columns or ASAM MDF4; bus logs LCM eventlogs and candump ``-L`` (:func:`bus_log_channel_counts`).
"""
from __future__ import annotations

import io
import os
import shutil
import stat
import tempfile
from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from seat_toolkit.logs import csv_text, field_csv, lcm_eventlog, plant_csv, plant_npy
from seat_toolkit.logs.candump import load_dbc
from seat_toolkit.logs.lcm_eventlog import LCM_SYNC, PLANT_STATE_CHANNEL
from seat_toolkit.logs.mdf import MDF_ID, read_mdf
from seat_toolkit.logs.meta import read_meta
from seat_toolkit.logs.plant_npy import NPY_MAGIC
from seat_toolkit.logs.plant_record import PLANT_COLUMNS
from seat_toolkit.logs.record import Log, PlantLog
from seat_toolkit.logs.validate import DT_REL_TOL, LogError, check_meta_rate, open_check

__all__ = ["sniff_format", "open_log", "SUMMARY_COLUMNS", "iter_plant_csv", "read_plant_csv",
           "bus_log_channel_counts"]

#: The plant columns a ride-comfort summary reads: time (s), seat and cab-floor accelerations (m/s^2).
SUMMARY_COLUMNS = ("t_s", "seat_acc_mps2", "cab_floor_acc_mps2")
_HEAD_BYTES = 4096


def _sniff_head(p: Path, head: bytes) -> str:
    """The format of the log `p` from its first bytes `head` (see :func:`sniff_format`)."""
    if not head:
        raise LogError(p, "empty file")
    if head.startswith(LCM_SYNC):
        return "lcm"
    if head.startswith(MDF_ID):
        return "mdf"
    if head.startswith(NPY_MAGIC):
        return "plant_npy"
    if b"\0" in head:
        raise LogError(p, "binary data that is neither an LCM eventlog (sync word 0xEDA1DA01), ASAM MDF "
                          "('MDF     ' at the start) nor NumPy .npy; text logs: CSV or candump -L")
    first = next((ln for ln in head.splitlines() if ln.strip()), b"")
    if first.lstrip().startswith(b"("):
        return "candump"
    return "plant_csv"


def _open_sniffed(path, plant_only: bool = False) -> tuple[Path, object, str]:
    """``(path, binary handle at an undefined position, format)`` of a log (the one open of the file).
    `plant_only`: a plant record, ``"plant_npy"`` by the ``.npy`` magic, else ``"plant_csv"`` (the CSV reader
    words any other problem)."""
    p = open_check(path)
    fh = open(p, "rb")
    try:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            fh = _spooled(fh)
        head = fh.read(_HEAD_BYTES)
        fmt = ("plant_npy" if head.startswith(NPY_MAGIC) else "plant_csv") if plant_only else _sniff_head(p, head)
        if fmt not in ("plant_csv", "candump") and getattr(fh, "spooled", False):
            kind = {"lcm": "an LCM eventlog", "mdf": "an MDF log", "plant_npy": "a .npy record"}[fmt]
            raise LogError(p, f"is a pipe, FIFO or device: {kind} must be a regular file (CSV logs can be piped)")
        return p, fh, fmt
    except BaseException:
        fh.close()
        raise


def _spooled(fh):
    """The whole content of the non-seekable `fh` (a pipe, FIFO, ``/dev/stdin``) copied into an anonymous
    temporary file (unlinked: nothing is left behind, even if killed), at its start; `fh` is closed.  The CSV
    reader reads a log more than once, so a pipe is read into a file first."""
    sp = tempfile.TemporaryFile()
    try:
        with fh:
            shutil.copyfileobj(fh, sp, 1 << 20)
        sp.seek(0)
        return _SpoolFile(sp)
    except BaseException:
        sp.close()
        raise


class _SpoolFile(io.BufferedRandom):
    """``io.BufferedRandom`` over the spool's raw file, with ``spooled = True``."""

    spooled = True

    def __init__(self, sp):
        super().__init__(sp.detach())


def sniff_format(path) -> str:
    """Guess a log's format from its content: ``"lcm"``, ``"mdf"`` (ASAM MDF), ``"plant_npy"`` (NumPy .npy),
    ``"candump"`` or ``"plant_csv"`` (any CSV with a header row)."""
    _, fh, fmt = _open_sniffed(path)
    fh.close()
    return fmt


def _source_text(kind: str, channels: dict) -> str:
    floor = channels.get("cab_floor_acc_mps2")
    return (f"{kind}: seat acceleration {channels['seat_acc_mps2']!r} (m/s^2), time {channels['time']!r} (s), "
            + (f"floor {floor!r} (m/s^2)" if floor else "no floor channel (no SEAT factor)"))


def _whole_log(path, whole: PlantLog, fmt: str, kind: str) -> Log:
    """A field log read whole (resampling needs the whole record) as a :class:`Log`."""
    return Log(str(path), fmt, whole.fs_hz, whole.meta, _source_text(kind, whole.meta["channels"]), dict(whole),
               iter(()), field=True)


def _check_options(p, fmt: str, named: bool, time_col, acc_col) -> None:
    """The formats the field-log options (``--time-col/--acc-col/--floor-col``) apply to."""
    if fmt == "candump":
        raise LogError(p, "a candump log carries no seat acceleration; summarise the plant CSV "
                          "or an LCM log with the plant state")
    if fmt in ("lcm", "plant_npy") and named:
        raise LogError(p, "--time-col/--acc-col/--floor-col apply to CSV and MDF logs; " +
                          (f"an LCM log is read from its {PLANT_STATE_CHANNEL} channel" if fmt == "lcm"
                           else "a plant .npy is read by its field names"))
    if fmt == "plant_csv" and named and not (time_col and acc_col):
        raise LogError(p, "a CSV with named columns needs both --time-col and --acc-col")


def _plant_stream(path, p: Path, fh, fmt: str, columns, rel_tol: float, stats: dict, meta: dict) -> Iterator:
    """The validated ``(fs_hz, chunk)`` stream of a plant record (CSV, ``.npy``, LCM plant state); `path` as
    given (the LCM messages name it so), `p` checked; a CSV's comment lines go into ``meta["comments"]``."""
    if fmt == "lcm":
        fh.close()
        return lcm_eventlog.iter_lcm_plant_state(path, columns, rel_tol=rel_tol)
    if fmt == "plant_npy":
        fh.close()
        want = list(dict.fromkeys(["t_s", *columns]))
        return plant_npy.validated_npy(p, plant_npy.load_plant_npy(p), want, rel_tol, stats=stats)
    header = csv_text.read_header(p, fh)
    if header.comments:
        meta.setdefault("comments", header.comments)
    return plant_csv.iter_plant_csv_rows(p, fh, header, columns, rel_tol)


def open_log(path, columns=SUMMARY_COLUMNS, time_col: str | None = None, acc_col: str | None = None,
             floor_col: str | None = None, rel_tol: float = DT_REL_TOL) -> Log:
    """Open a seat-acceleration log of any format, read its metadata and validate its first chunk.

    Parameters
    ----------
    path : path-like
        A plant CSV or ``.npy``, an LCM eventlog with the plant state, or a field log (a CSV with the columns
        named below, ASAM MDF4).
    columns : sequence of str
        Plant records: the columns to read (``t_s`` always).
    time_col, acc_col, floor_col : str, optional
        Field logs: the time column in s (CSV only), the seat vertical and the cab-floor acceleration in m/s^2
        (CSV columns or MDF channels).

    Returns
    -------
    Log
        ``fs_hz``, ``dt_median_s``, ``meta``, ``source`` and the columns (:meth:`Log.chunks` streams them,
        :meth:`Log.columns` joins them).  Plant records: the meta data are the side file and the CSV's comment
        lines (``comments``), the rate is checked against its ``sample_rate_hz``.  Field logs are read whole.

    Raises
    ------
    LogError
        Bad input: the message names the file, the line or sample, and the problem.
    """
    named = bool(time_col or acc_col or floor_col)
    p, fh, fmt = _open_sniffed(path)
    stream = None
    try:
        _check_options(path, fmt, named, time_col, acc_col)
        if fmt == "mdf":       # time_col is for CSVs (a report may mix both): an MDF channel's time is its master
            fh.close()
            return _whole_log(path, read_mdf(p, acc_col, floor_col), "mdf", "MDF")
        if named:
            header = csv_text.read_header(p, fh)
            cols = field_csv.field_columns(p, header, time_col, acc_col, floor_col)
            fs, whole = field_csv.concatenated(field_csv.iter_field_rows(p, fh, header, cols, rel_tol))
            meta = {"channels": field_csv.channels_used(time_col, acc_col, floor_col)}
            return _whole_log(path, PlantLog(whole, fs_hz=fs, path=str(path), meta=meta), "field_csv", "CSV")
        meta = read_meta(path)
        stats: dict = {}
        stream = _plant_stream(path, p, fh, fmt, columns, rel_tol, stats, meta)
        fs, first = next(iter(stream))
        check_meta_rate(path, fs, meta)
    except BaseException:
        fh.close()
        if stream is not None:
            stream.close()
        raise
    source = {"lcm": f"LCM channel {PLANT_STATE_CHANNEL}: ", "plant_npy": "plant .npy: "}.get(
        fmt, "plant CSV: ") + ", ".join(columns)
    return Log(str(path), fmt, fs, meta, source, first, stream, dt_median_s=stats.get("dt_median_s"),
               close=getattr(stream, "close", None))


def iter_plant_csv(path, columns=None, rel_tol: float = DT_REL_TOL,
                   block_bytes: int = csv_text.BLOCK_BYTES) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
    """Stream a plant record (CSV, or the ``.npy`` as one chunk) in validated chunks.

    Parameters
    ----------
    path : path-like
    columns : sequence of str, optional
        Columns to return (default :data:`PLANT_COLUMNS`); ``t_s`` is always read.  All of
        :data:`PLANT_COLUMNS` must be present in the header regardless.
    rel_tol : float
        Allowed relative deviation of each time step from the nominal one (robust mean step of the first chunk).

    Yields
    ------
    (fs_hz, chunk)
        Nominal sample rate in Hz and a dict ``column -> float64 array`` for consecutive rows.

    Raises
    ------
    LogError
        Missing columns, non-numeric / NaN / infinite values, non-increasing time, non-uniform sampling,
        fewer than 2 data rows — naming the file and line.
    """
    p, fh, fmt = _open_sniffed(path, plant_only=True)
    if fmt == "plant_npy":
        fh.close()
        want = list(dict.fromkeys(["t_s", *(columns or PLANT_COLUMNS)]))
        yield from plant_npy.validated_npy(p, plant_npy.load_plant_npy(p), want, rel_tol)
        return
    try:
        header = csv_text.read_header(p, fh)
    except BaseException:
        fh.close()
        raise
    yield from plant_csv.iter_plant_csv_rows(p, fh, header, columns, rel_tol, block_bytes)


def _csv_whole(p: Path, fh, columns, rel_tol: float, with_meta: bool) -> PlantLog:
    header = csv_text.read_header(p, fh)
    fs, cols = field_csv.concatenated(plant_csv.iter_plant_csv_rows(p, fh, header, columns, rel_tol))
    out = PlantLog(cols, fs_hz=fs, path=str(p))
    if with_meta:
        out.meta = read_meta(p)
        if header.comments:
            out.meta.setdefault("comments", header.comments)
    return out


def read_plant_csv(path, columns=None, rel_tol: float = DT_REL_TOL, contiguous: bool = False,
                   with_meta: bool = True) -> PlantLog:
    """Read and validate a whole plant log: the CSV or the ``.npy`` record (``roller_plant --out FILE.npy``).

    Parameters
    ----------
    contiguous : bool
        From a ``.npy``: return contiguous copies of the columns (validated on the copies) instead of the
        strided views of its rows, for code that makes several passes over them.
    with_meta : bool
        Read the side file / comment lines into ``meta``; False: ``meta`` is ``{}`` (for callers that use only
        the columns).

    Returns
    -------
    PlantLog
        dict ``column -> float64 array`` (the columns :data:`PLANT_COLUMNS` by default), with attributes
        ``fs_hz`` (nominal sample rate, Hz), ``path``, ``meta`` (side file / comment lines) and
        ``dt_median_s`` (median time step of the whole record in s from a ``.npy``, else None).  From a
        ``.npy`` the arrays are read-only views of the memory-mapped file (no copy) unless `contiguous`.
    """
    p, fh, fmt = _open_sniffed(path, plant_only=True)
    with fh:
        if fmt != "plant_npy":
            out = _csv_whole(p, fh, columns, rel_tol, with_meta)
            out.path = str(path)
            return out
    stats: dict = {}
    want = list(dict.fromkeys(["t_s", *(columns or PLANT_COLUMNS)]))
    (fs, chunk), = list(plant_npy.validated_npy(p, plant_npy.load_plant_npy(p), want, rel_tol, contiguous, stats))
    return PlantLog(chunk, fs_hz=fs, path=str(path), dt_median_s=stats.get("dt_median_s"),
                    meta=read_meta(path) if with_meta else {})


def bus_log_channel_counts(path, dbc=None) -> dict:
    """Events per channel of a bus log, ``{}`` when the file does not exist.

    Parameters
    ----------
    path : path-like
        An LCM eventlog (counted by channel name, up to the first torn or corrupt event:
        :func:`seat_toolkit.logs.lcm_eventlog.iter_frames`) or a candump ``-L`` log (counted by the frame's message name in the DBC, :func:`load_dbc`;
        an identifier the DBC does not know by its hex value; up to the first line that is not a frame).
    dbc : path-like or cantools Database, optional
        For candump logs (see :func:`load_dbc`).
    """
    p = Path(path)
    if not p.is_file():
        return {}
    counts: dict[str, int] = defaultdict(int)
    with open(p, "rb") as fh:
        head = fh.read(4)
    if head == LCM_SYNC:
        for ev in lcm_eventlog.iter_frames(p, strict=False):
            counts[ev.channel] += 1
        return dict(counts)
    import can

    names = {m.frame_id: m.name for m in load_dbc(dbc).messages}
    with open(p, "r", encoding="utf-8", errors="replace") as fh:
        try:
            for msg in can.io.CanutilsLogReader(fh):
                counts[names.get(msg.arbitration_id, f"{msg.arbitration_id:X}")] += 1
        except (ValueError, IndexError):       # a torn last line of an interrupted recording
            pass
    return dict(counts)
