"""LCM eventlogs: every event decoded by its type fingerprint with the project's generated types (imported on
first use), and the plant-state channel as plant columns, streamed and validated.

The events are framed here (:func:`iter_frames`), not by ``lcm.EventLog``: liblcm's reader says that a log is
corrupt only by printing to the process's stderr and stopping, so telling a corrupt log from its end meant
redirecting file descriptor 2 of the whole process around every event -- which, with other threads running (the
sweep's pool, the progress bar), swallowed their output and made the SIL's bus-log check count a complete log as
incomplete (2 of 3 runs of ``./tools/experiment``'s paper point on the 2-CPU machine).  The format is LCM's
eventlog (lcm-proj.github.io, "Log file format"): per event a 28-byte big-endian header -- sync word 0xEDA1DA01,
int64 event number, int64 timestamp (µs), int32 channel length, int32 data length -- then the channel name and
the data.  ``tests/analysis/test_bus_log_counts.py`` checks the framing against logs liblcm wrote.
"""
from __future__ import annotations

import functools
import mmap
import struct
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

import numpy as np

from seat_toolkit.logs.record import PlantLog
from seat_toolkit.logs.validate import (DT_REL_TOL, LogError, TooFew, median_uniform_step_s, open_check,
                                        validate_stream)

__all__ = ["LcmLog", "LcmEvent", "LCM_SYNC", "LCM_PYTHON_DIR", "PLANT_STATE_CHANNEL", "load_lcm_types",
           "iter_frames", "iter_lcm_events", "read_lcm_log", "iter_lcm_plant_state", "plant_columns_from_lcm"]

#: The first bytes of an LCM eventlog (the sync word of its first event).
LCM_SYNC = b"\xed\xa1\xda\x01"
#: Where tools/protogen puts the lcm-gen Python package ``seat_lcm`` (``_protocol`` is firmware/protocol: a
#: symlink in the source tree, copied into the wheel as package data).
LCM_PYTHON_DIR = Path(__file__).resolve().parent.parent / "_protocol" / "generated" / "lcm" / "python"
#: Channel on which the plant publishes ``seat_lcm.plant_state`` (firmware/protocol/seat_plant.lcm).
PLANT_STATE_CHANNEL = "SEAT_PLANT_STATE"
#: An event's header: sync word, event number, timestamp in µs, channel length, data length (big-endian).
_HEADER = struct.Struct(">Iqqii")
_SYNC_WORD = int.from_bytes(LCM_SYNC, "big")
#: LCM's longest channel name, bytes (LCM_MAX_CHANNEL_NAME_LENGTH)
_MAX_CHANNEL = 63


class LcmEvent(NamedTuple):
    """One event of an LCM eventlog: ``eventnum``, ``timestamp`` (µs, the recorder's clock), ``channel``,
    ``data`` (the encoded message)."""

    eventnum: int
    timestamp: int
    channel: str
    data: bytes


def iter_frames(path, strict: bool = True):
    """The events of an LCM eventlog, in file order (the file memory-mapped: bounded memory).

    Parameters
    ----------
    path : path-like
        The eventlog.
    strict : bool
        A bad sync word, an impossible length or a torn tail raises :class:`LogError` (naming the byte and the
        event before it); with ``strict=False`` the events end there silently (a recording cut short).

    Yields
    ------
    LcmEvent
    """
    p = Path(path)
    with open(p, "rb") as fh:
        size = p.stat().st_size
        if size == 0:
            return
        with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            off, n, hsize = 0, 0, _HEADER.size
            while off < size:
                problem = None
                if off + hsize > size:
                    problem = "torn"
                else:
                    sync, num, utime, clen, dlen = _HEADER.unpack_from(mm, off)
                    if sync != _SYNC_WORD:
                        problem = f"no sync word 0xEDA1DA01 at byte {off}"
                    elif not (0 < clen <= _MAX_CHANNEL) or dlen < 0:
                        problem = f"impossible channel/data length {clen}/{dlen} at byte {off}"
                    elif off + hsize + clen + dlen > size:
                        problem = "torn"
                if problem is not None:
                    if not strict:
                        return
                    if problem == "torn":
                        raise LogError(p, f"truncated or corrupt LCM eventlog: {size - off} bytes after event {n - 1} "
                                          f"(byte {off}) are not a whole event")
                    raise LogError(p, f"corrupt LCM eventlog: {problem} (after {n} whole events)")
                c0 = off + hsize
                channel = mm[c0:c0 + clen].decode("utf-8", "replace")
                data = mm[c0 + clen:c0 + clen + dlen]
                yield LcmEvent(num, utime, channel, data)
                n += 1
                off = c0 + clen + dlen


class LcmLog(dict):
    """An LCM eventlog: ``channel -> dict`` with ``log_utime_us`` (int64 array), ``type`` (str) and one
    numpy array per decoded scalar field (list fields as object arrays).  Attribute ``undecoded``:
    ``channel -> count`` of events whose type fingerprint is unknown."""

    undecoded: dict
    path: str


@functools.lru_cache(maxsize=1)
def _project_types_package():
    """The generated package ``seat_lcm`` (:data:`LCM_PYTHON_DIR`), imported from its file on first use and
    registered as ``seat_lcm`` (the module already imported under that name if there is one); None when the
    types have not been generated."""
    import importlib.util
    import sys

    if "seat_lcm" in sys.modules:
        return sys.modules["seat_lcm"]
    init = LCM_PYTHON_DIR / "seat_lcm" / "__init__.py"
    if not init.is_file():
        return None
    spec = importlib.util.spec_from_file_location("seat_lcm", init, submodule_search_locations=[str(init.parent)])
    mod = importlib.util.module_from_spec(spec)
    sys.modules["seat_lcm"] = mod
    try:
        spec.loader.exec_module(mod)
    except BaseException:
        del sys.modules["seat_lcm"]
        raise
    return mod


def load_lcm_types(modules=None) -> list[type]:
    """LCM message classes to decode with.

    Parameters
    ----------
    modules : iterable of module or class, optional
        Generated LCM Python modules/packages or classes.  Default: the project's generated types if
        present: package ``seat_lcm`` in :data:`LCM_PYTHON_DIR` (generated by ``tools/protogen`` with
        lcm-gen from ``firmware/protocol/*.lcm``), imported on first use.
    """
    import inspect

    found: list[type] = []
    if modules is None:
        pkg = _project_types_package()
        modules = [] if pkg is None else [pkg]
    for m in modules:
        if inspect.isclass(m):
            found.append(m)
            continue
        for _, obj in inspect.getmembers(m, inspect.isclass):
            if hasattr(obj, "_get_packed_fingerprint") and hasattr(obj, "decode"):
                found.append(obj)
    return found


def iter_lcm_events(path, types=None, channels=None):
    """Decoded events of an LCM eventlog, in log order.

    Yields
    ------
    (channel, type_name, log_utime_us, msg)
        ``msg`` is the decoded LCM object, or None for an unknown fingerprint (then ``type_name`` is None).
        Events on channels not in `channels` (if given) are skipped without decoding.

    Raises
    ------
    LogError
        Not an eventlog, undecodable event, no events, a corrupt event or a torn tail (:func:`iter_frames`).
    """
    p = open_check(path)
    with open(p, "rb") as fh:
        head = fh.read(4)
    if head != LCM_SYNC:
        raise LogError(p, "not an LCM eventlog (no 0xEDA1DA01 sync word at the start)")
    by_fp = {c._get_packed_fingerprint(): c for c in load_lcm_types(types)}
    n = 0
    for ev in iter_frames(p):
        n += 1
        if channels is not None and ev.channel not in channels:
            continue
        cls = by_fp.get(bytes(ev.data[:8]))
        if cls is None:
            yield ev.channel, None, ev.timestamp, None
            continue
        try:
            msg = cls.decode(ev.data)
        except Exception as e:  # noqa: BLE001 - lcm raises ValueError/struct.error on truncated data
            raise LogError(p, f"event {ev.eventnum} on {ev.channel}: cannot decode as {cls.__name__}: {e}")
        yield ev.channel, cls.__name__, ev.timestamp, msg
    if n == 0:
        raise LogError(p, "LCM eventlog has no events")


def read_lcm_log(path, types=None) -> LcmLog:
    """Read a whole LCM eventlog (``lcm.EventLog``), decoding each event by its type fingerprint.

    Parameters
    ----------
    path : path-like
    types : list of LCM classes / modules, optional
        See :func:`load_lcm_types` (default: the project's generated types).
    """
    rows: dict[str, dict[str, list]] = {}
    undecoded: dict[str, int] = defaultdict(int)
    for channel, tname, utime, msg in iter_lcm_events(path, types):
        if msg is None:
            undecoded[channel] += 1
            continue
        ch = rows.setdefault(channel, {"log_utime_us": [], "type": tname})
        if ch["type"] != tname:
            raise LogError(path, f"channel {channel} carries both {ch['type']} and {tname}")
        ch["log_utime_us"].append(utime)
        for f in msg.__slots__:
            ch.setdefault(f, []).append(getattr(msg, f))
    out = LcmLog()
    for chname, ch in rows.items():
        d = {"type": ch.pop("type"), "log_utime_us": np.asarray(ch.pop("log_utime_us"), dtype=np.int64)}
        for f, v in ch.items():
            try:
                d[f] = np.asarray(v, dtype=float)          # fixed-size LCM arrays: 2-D
            except (TypeError, ValueError):
                d[f] = np.asarray(v, dtype=object)
        out[chname] = d
    out.undecoded, out.path = dict(undecoded), str(path)
    return out


def iter_lcm_plant_state(path, columns=("t_s", "seat_acc_mps2", "cab_floor_acc_mps2"), types=None,
                         channel: str = PLANT_STATE_CHANNEL, rel_tol: float = DT_REL_TOL,
                         chunk_rows: int = 20000):
    """Stream the plant-state channel of an LCM eventlog in validated chunks, like :func:`iter_plant_csv`.

    Yields ``(fs_hz, chunk)``; errors name the sample number on the channel.
    """
    want = list(dict.fromkeys(["t_s", *columns]))

    def chunks():
        buf = {c: [] for c in want}
        seen = False
        seq_prev = None
        i = 0
        for _, tname, _, msg in iter_lcm_events(path, types, channels={channel}):
            if msg is None:
                raise LogError(path, f"channel {channel}: unknown LCM type (fingerprint not in the project's types)")
            if not seen:
                missing = [c for c in want if not hasattr(msg, c)]
                if missing:
                    raise LogError(path, f"channel {channel} ({tname}) has no field(s) {', '.join(missing)}")
                seen = True
            seq = getattr(msg, "seq", None)      # plant_state.seq: +1 per sample, so lost messages show
            if seq is not None and seq_prev is not None and seq != seq_prev + 1:
                raise LogError(path, f"{channel} sample {i}: seq jumps {seq_prev} -> {seq}: "
                                     f"{seq - seq_prev - 1} sample(s) missing from the log (the recorder "
                                     f"dropped messages)" if seq > seq_prev else
                                     f"{channel} sample {i}: seq goes back {seq_prev} -> {seq}")
            seq_prev = seq
            i += 1
            for c in want:
                buf[c].append(getattr(msg, c))
            if len(buf["t_s"]) >= chunk_rows:
                yield {c: np.asarray(v, dtype=float) for c, v in buf.items()}
                buf = {c: [] for c in want}
        if buf["t_s"]:
            yield {c: np.asarray(v, dtype=float) for c, v in buf.items()}

    try:
        yield from validate_stream(path, chunks(), want, rel_tol, lambda i: (None, f"{channel} sample {i}: "))
    except TooFew as e:
        raise LogError(path, f"channel {channel}: {e.n} sample(s); at least 2 are needed") from None


def plant_columns_from_lcm(log: LcmLog, rel_tol: float = DT_REL_TOL) -> PlantLog:
    """The plant-state channel of an LCM log as plant columns (the channel whose type has
    ``seat_acc_mps2``); time from its ``t_s`` field, else the log timestamps."""
    chans = [c for c, d in log.items() if "seat_acc_mps2" in d]
    if PLANT_STATE_CHANNEL in chans:
        chans = [PLANT_STATE_CHANNEL]
    if not chans:
        raise LogError(log.path, "no channel with a seat_acc_mps2 field (plant state) in this LCM log")
    if len(chans) > 1:
        raise LogError(log.path, f"several plant-state channels: {', '.join(sorted(chans))}")
    d = log[chans[0]]
    t = d["t_s"] if "t_s" in d else d["log_utime_us"] * 1e-6
    out = PlantLog({k: v for k, v in d.items()
                    if isinstance(v, np.ndarray) and v.dtype != object and v.ndim == 1})
    out["t_s"] = np.asarray(t, dtype=float)
    dt_nom = median_uniform_step_s(log.path, out["t_s"], f"channel {chans[0]}: ", rel_tol)
    out.fs_hz, out.path, out.meta = 1.0 / dt_nom, log.path, {"lcm_channel": chans[0]}
    return out
