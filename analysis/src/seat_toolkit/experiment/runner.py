"""One run = one Dask task: start the plant (or run the SIL), compute the metrics, return a result row.

The task never raises for a failed run: the row carries ``status = "failed"`` and the error (exit code and
the last lines of stderr), so one bad point does not stop a sweep.
"""
from __future__ import annotations

import contextlib
import json
import locale
import os
import select
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from pathlib import Path

from seat_toolkit.experiment import paths
from seat_toolkit.experiment.spec import PARAMS, Run, format_value
from seat_toolkit.sil import procs as sil_procs   # light: the standard library only

#: exit codes of roller_plant (plant contract)
EXIT_TEXT = {2: "bad input", 3: "divergence"}

#: file name of a run's plant record in its temporary work folder: the plant's binary ``.npy`` record (the
#: same columns and doubles as its CSV; read with numpy.load, no text parsing)
RECORD_NAME = "plant.npy"
#: file name of a kept run's record (``keep_csv = true``): the CSV, for users
KEPT_NAME = "plant.csv"


class Stopped(Exception):
    """The run was not finished: :func:`stop_children` stopped its plant (the sweep got a signal)."""


#: the plant processes running now (each the leader of its own process group; the value: its run's stop token)
#: and the stops; both changed only under the lock, so that no plant starts after :func:`stop_children`
_LIVE: dict = {}
_LIVE_LOCK = threading.Lock()
_FLAGS = sil_procs.StopFlags()


def stop_children(token: str | None = None) -> int:
    """Kill the process group of every running plant of the stop token `token` (a sweep batch's:
    :func:`execute`'s ``stop_token``) and of every SIL child of it (ECU, plant, recorder: the registry of
    :func:`seat_toolkit.sil.procs.stop_registered`) with SIGKILL, and start no new one of `token`; the runs
    raise :class:`Stopped`. With `token` None: every plant and SIL child of this process, and no new one at all
    (the stop of a process that runs one sweep). The runs of other tokens (another sweep on the same Dask
    worker) go on. Returns the number of plants and SIL children killed."""
    with _LIVE_LOCK:                # under the lock: no pid of the set is reaped (and reused) meanwhile
        _FLAGS.stop(token)
        hit = [proc for proc, t in _LIVE.items() if _FLAGS.reaches(token, t)]
        for proc in hit:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
    return len(hit) + sil_procs.stop_registered(token)


def allow_runs(token: str | None = None) -> None:
    """Undo :func:`stop_children` of `token` (None: the stop of every run; a batch's token stays stopped, and is
    forgotten after :attr:`seat_toolkit.sil.procs.StopFlags.MAX_TOKENS` newer ones): plants and SIL children of
    it start again."""
    with _LIVE_LOCK:
        _FLAGS.allow(token)
    sil_procs.allow_starts(token)


def plant_command(run: Run, plant: str, out_csv: str) -> list:
    """The ``roller_plant`` argv for a run (transport ``plant``)."""
    cmd = [str(plant)]
    for name, value in run.params:
        opt = PARAMS[name][0]
        if opt is not None:
            cmd += [opt, format_value(value)]
    for key, value in run.sets:
        cmd += ["--set", f"{key}={format_value(value)}"]
    cmd += ["--out", out_csv]
    return cmd


def sil_args(run: Run, out_dir: str, plant: str, timeout_s: float) -> list:
    """The options of the SIL run (:func:`seat_toolkit.sil.cli.run`, the ``tools/sil`` command line) for a run with
    transport ``sil-lcm`` / ``sil-vcan``: the binaries of ``plant``'s build, the plant killed after ``timeout_s``;
    ``driver_mass`` and the run's ``set`` table as the plant's ``--set`` keys."""
    p = run.p
    bus = p["transport"].split("-", 1)[1]
    cmd = ["--bus", bus, "--seat", p["seat"], "--build", str(Path(plant).resolve().parent.parent)]
    if "duration" in p:
        cmd += ["--duration", format_value(p["duration"])]
    if "seed" in p:
        cmd += ["--seed", format_value(p["seed"])]
    if "profile" in p:
        cmd += ["--profile", p["profile"]]
    if "floor" in p:
        cmd += ["--floor", p["floor"]]
    if "driver_mass" in p:                      # tools/sil has no --driver-mass: the plant's key
        cmd += ["--set", f"seat.mass_kg={format_value(p['driver_mass'])}"]
    for key, value in run.sets:
        cmd += ["--set", f"{key}={format_value(value)}"]
    # --reference: the SIL run also runs the in-process --controller firmware run and compares bit for bit
    return cmd + ["--reference", "--timeout", f"{timeout_s:g}", "--out", out_dir]


def sil_fields(result_json: Path) -> dict:
    """The SIL facts worth a column: bus path (host/VM), real-time factor, misses, bit-identity to in-process."""
    try:
        r = json.loads(result_json.read_text())
    except (OSError, ValueError):
        return {}
    pb = r.get("plant_bus") if isinstance(r.get("plant_bus"), dict) else {}
    ref = r.get("reference") if isinstance(r.get("reference"), dict) else {}
    return {"sil_bus": str(r.get("bus", "")), "sil_path": str(r.get("path", "")), "sil_rtf": r.get("rtf"),
            "sil_misses": pb.get("misses"), "sil_bit_identical": ref.get("identical")}


def _tail(text: str, n: int = 6) -> str:
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    return " | ".join(lines[-n:])[-800:]


def _run(cmd: list, out_f, err_f, timeout_s: float, token: str | None = None) -> int:
    """Run `cmd` (stdin from /dev/null, stdout and stderr into the files `out_f`, `err_f`) and return its exit
    status as ``subprocess`` gives it; kill it and raise ``subprocess.TimeoutExpired`` after `timeout_s`
    seconds.  The wait is one ``poll`` of a pidfd (woken by the exit), not ``Popen.wait``'s sleep loop.
    The child leads its own process group, killed on any exception, registered under the stop token `token`;
    after :func:`stop_children` of `token` (or of every run) this raises :class:`Stopped` instead of starting or
    reporting a killed child."""
    with _LIVE_LOCK:
        if _FLAGS.stopped(token):
            raise Stopped("the sweep is stopping")
        # its own process group: a terminal's Ctrl-C reaches this process only, which then kills the group
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=out_f, stderr=err_f,  # inherited environment
                                process_group=0)
        _LIVE[proc] = token
    try:
        rc = _wait(proc, cmd, timeout_s)
    except BaseException:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        raise
    finally:
        with _LIVE_LOCK:
            _LIVE.pop(proc, None)
            stopped = _FLAGS.stopped(token)
    if rc < 0 and stopped:
        raise Stopped(f"plant stopped by signal {-rc}")
    return rc


def _wait(proc, cmd: list, timeout_s: float) -> int:
    """The exit status of ``proc``; ``subprocess.TimeoutExpired`` after `timeout_s` seconds."""
    try:
        fd = os.pidfd_open(proc.pid)
    except (AttributeError, OSError):           # no pidfd (old kernel): subprocess's own wait
        return proc.wait(timeout=timeout_s)
    try:
        poller = select.poll()
        poller.register(fd, select.POLLIN)
        if not poller.poll(max(0, int(timeout_s * 1000))):
            raise subprocess.TimeoutExpired(cmd, timeout_s)
    finally:
        os.close(fd)
    with _LIVE_LOCK:                    # out of stop_children's reach before its pid is freed
        _LIVE.pop(proc, None)
    return proc.wait()


def _remove(work: Path) -> None:
    """Remove a run's temporary folder (its files are flat: the record, meta data, logs)."""
    try:
        with os.scandir(work) as it:
            for e in it:
                os.unlink(e.path)
        os.rmdir(work)
    except OSError:                                 # a sub-folder (the SIL run's) or a vanished file
        shutil.rmtree(work, ignore_errors=True)


def _scratch_file(work: Path):
    """An unnamed read/write binary file for a child's output: a memfd (no file system), else a temporary
    file in `work`."""
    try:
        return open(os.memfd_create("seat-run-output", os.MFD_CLOEXEC), "w+b")
    except (AttributeError, OSError):
        return tempfile.TemporaryFile(dir=work)


def _bytes(f) -> bytes:
    """Everything written to the file `f` so far."""
    f.seek(0)
    return f.read()


def _text(f) -> str:
    """The file `f` decoded as ``subprocess.run(..., text=True)`` decodes a child's output (locale encoding,
    universal newlines)."""
    return _bytes(f).decode(locale.getpreferredencoding(False)).replace("\r\n", "\n").replace("\r", "\n")


def _run_plant(cmd: list, work: Path, record: Path, keep: bool, timeout_s: float, token: str | None = None) -> tuple:
    """Run the plant command ``cmd`` (under the stop token `token`): (exit status, its stderr + stdout when a row
    or run.log needs it). With ``keep`` the command and its output go to ``work/run.log``."""
    # the child's output goes to two unnamed in-memory files, read only when a row or run.log needs it: no
    # pipes for this thread to poll while the plant runs, nothing decoded for a quiet successful run
    with _scratch_file(work) as out_f, _scratch_file(work) as err_f:
        try:
            rc = _run(cmd, out_f, err_f, timeout_s, token)
            err = ""
            if rc != 0 or keep or not record.exists():
                out, err_text = _text(out_f), _text(err_f)
                err = err_text + out
                if keep:
                    (work / "run.log").write_text("$ " + " ".join(cmd) + "\n" + out + err_text)
        except subprocess.TimeoutExpired:
            rc, err = -1, f"timeout after {timeout_s:.0f} s: {(_bytes(err_f) or b'')!r}"
        except OSError as e:
            rc, err = -1, f"cannot start {cmd[0]}: {e.strerror}"
    return rc, err


def _run_sil(args: list, work: Path, token: str | None = None) -> tuple:
    """The SIL run of ``args`` in this process (:func:`seat_toolkit.sil.cli.run`, quiet), its children registered
    under the stop token `token`: (exit status, its one-line result; a refused argument is one line on this
    process's stderr)."""
    from seat_toolkit.sil import cli as sil_cli

    try:
        with sil_procs.stop_token(token):
            rc = sil_cli.run(args, quiet=True)
    except sil_procs.Stopped as e:                 # stop_children killed its ECU / plant: no row, as for a plant
        raise Stopped(str(e)) from None
    result = work / "result.txt"
    return rc, (result.read_text() if result.exists() else "the SIL run wrote no result (see stderr)")


def meta_fields(meta: Path) -> dict:
    """The columns taken from a run's ``.meta.json``: plant version, the seat's c_s / end stop / deflection
    limit, the end-stop impacts (whole run: the plant counts from t = 0) and peak force, and with the firmware
    controller the SpecHash of its tables (``spec_hash16``)."""
    row = {}
    try:
        m = json.loads(meta.read_text())
    except (OSError, ValueError):
        return row
    row["plant_version"] = str(m.get("version", ""))
    seat_cfg = (m.get("config") or {}).get("seat") or {}
    for k in ("c_s_Nspm", "end_stop_m", "defl_limit_m"):
        if isinstance(seat_cfg.get(k), (int, float)):
            row[k] = float(seat_cfg[k])
    ctrl = m.get("controller_meta") if isinstance(m.get("controller_meta"), dict) else {}
    if isinstance(ctrl.get("spec_hash16"), int):  # --controller firmware: the SpecHash of the tables it ran
        row["spec_hash16"] = int(ctrl["spec_hash16"])
    stops = m.get("end_stops") if isinstance(m.get("end_stops"), dict) else {}
    if isinstance(stops.get("impacts"), (int, float)):
        row["end_stop_impacts"] = int(stops["impacts"])
        row["end_stop_peak_force_N"] = float(stops.get("peak_force_N", 0.0))
    return row


def _work_folder(run_id: str, keep_dir: str | None) -> Path:
    """The run's folder: ``keep_dir/<run_id>/`` (emptied) or a new temporary one."""
    if not keep_dir:
        return Path(tempfile.mkdtemp(prefix=f"seat-run-{run_id}-"))
    work = Path(keep_dir) / run_id
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    return work


def execute(run: Run, run_id: str, plant: str | None = None, keep_dir: str | None = None, skip_s: float = 0.0,
            timeout_s: float | None = None, analyse=None, stop_token: str | None = None) -> dict:
    """Run the simulation of ``run`` and return its result row (params, status, error, metrics).

    Parameters
    ----------
    run : Run
        The run's parameters.
    run_id : str
        Its id (names the kept folder).
    plant : str, optional
        Path of ``roller_plant`` (default: :func:`seat_toolkit.experiment.paths.plant_path`); the SIL
        transports run the SIL (:mod:`seat_toolkit.sil`) in this process with the binaries of its build.
    keep_dir : str, optional
        Keep the run's files under ``keep_dir/<run_id>/`` (plant.csv, meta, logs); otherwise the plant
        writes its ``.npy`` record into a temporary folder on the worker, removed after the metrics.
    skip_s : float
        Transient discarded before the metrics, s.
    timeout_s : float, optional
        Wall-clock limit of the plant, s (default 60 s + 20 x the simulated duration).
    analyse : callable, optional
        ``analyse(record_path) -> dict`` of the row's figures instead of
        :func:`seat_toolkit.analysis.metrics.metrics_from_csv` (picklable for Dask: a module-level function
        or a ``functools.partial`` of one).
    stop_token : str, optional
        The run's batch (:func:`seat_toolkit.experiment.sweep.run_batch`'s token): its plant and SIL children
        are registered under it, and :func:`stop_children` of it (or of None) stops them.
    """
    plant = str(plant or paths.plant_path())
    p = run.p
    row = {"id": run_id, "label": run.label()}
    row.update({k: v for k, v in run.params})
    row.update({f"set.{k}": format_value(v) for k, v in run.sets})
    work = _work_folder(run_id, keep_dir)
    transport = p.get("transport", "plant")
    if timeout_s is None:
        timeout_s = 60.0 + 20.0 * float(p.get("duration", 60.0))
    try:
        t0 = time.perf_counter()
        if transport == "plant":
            csv = work / (KEPT_NAME if keep_dir else RECORD_NAME)
            rc, err = _run_plant(plant_command(run, plant, str(csv)), work, csv, bool(keep_dir), timeout_s,
                                 stop_token)
        else:
            csv = work / "plant.csv"  # the SIL run writes DIR/plant.csv
            rc, err = _run_sil(sil_args(run, str(work), plant, timeout_s), work, stop_token)
        row["wall_s"] = round(time.perf_counter() - t0, 3)
        row["exit_code"] = rc
        return _finish_row(row, rc, err, csv, work, keep_dir, skip_s, analyse, transport)
    except BaseException:
        if keep_dir:                    # an unfinished run keeps nothing half-written
            shutil.rmtree(work, ignore_errors=True)
        raise
    finally:
        if not keep_dir:
            _remove(work)


def _finish_row(row: dict, rc: int, err: str, csv: Path, work: Path, keep_dir, skip_s: float, analyse,
                transport: str) -> dict:
    """The row of a finished run: its error, or its metrics (``analyse`` or the sweep's) and meta data."""
    if rc != 0:
        why = EXIT_TEXT.get(rc, "error")
        if not keep_dir:  # the plant names the partial record it kept: in the temporary folder, removed below
            err = err.replace(str(work) + os.sep, "<removed run folder>" + os.sep)
        row.update(status="failed", error=f"exit {rc} ({why}): {_tail(err)}"
                   + ("" if keep_dir or rc != 3 else "; a sweep spec's keep_csv = true keeps the partial record under runs/<id>/"))
        return row
    if not csv.exists():
        row.update(status="failed", error=f"exit 0 but no {csv.name} written: {_tail(err)}")
        return row
    try:
        if analyse is None:
            from seat_toolkit.analysis import metrics as metrics_mod   # numpy, scipy.signal: first use only

            row.update(metrics_mod.metrics_from_csv(csv, skip_s=skip_s))
        else:
            row.update(analyse(csv))
    except Exception as e:  # noqa: BLE001 - any analysis error is this run's error
        row.update(status="failed", error=f"metrics: {type(e).__name__}: {e}")
        return row
    meta = csv.with_name(csv.name + ".meta.json")
    if meta.exists():
        row.update(meta_fields(meta))
    if transport != "plant":
        row.update(sil_fields(work / "result.json"))
    row["status"] = "ok"
    row["error"] = ""
    if keep_dir:
        row["csv"] = str(csv)
    return row
