"""``tools/sweep SPEC.toml [--scheduler tcp://HOST:PORT] [--workers N] -o DIR``: sweeps on this machine or on dask.distributed.

Each run of the spec (:mod:`seat_toolkit.experiment.spec`) is one task
(:func:`seat_toolkit.experiment.runner.execute`): on a :class:`LocalPool` of N threads on this machine
(default), or on the workers of an existing Dask scheduler (``--scheduler``).
Outputs in DIR:

``runs.jsonl``
    the journal: one JSON row per finished run, appended as results arrive. A run whose id (hash of its
    parameters and of the plant binary) has an ``ok`` row is skipped on the next invocation (resume);
    failed runs are retried. A damaged line (torn by a crash, not UTF-8 JSON) is skipped with one warning
    line naming the file and line, and its run is run again; a torn last line is cut off before appending.
``results.csv``, ``results.parquet``
    one row per run of the spec, in spec order: parameters, ``status`` (ok/failed), ``error``, the metrics
    of :data:`seat_toolkit.analysis.metrics.METRICS`, wall time, plant version. Written atomically at the end
    (a temporary file of this process in DIR, renamed).
``sweep.lock``
    held (``flock``) by the sweep writing DIR, and naming its pid: a second sweep into DIR is refused.
``runs/<id>/``
    only with ``keep_csv = true``: each run's plant CSV and log.

These names must be absent or regular files: a symbolic link, folder, FIFO or device in their place is
refused (exit 2), never replaced or followed. SIGINT, SIGTERM and SIGHUP kill the running plants' process
groups (with ``--scheduler``, those on every worker of the scheduler: :func:`stop_remote`), journal the runs that
finished, remove the runs' temporary folders and exit 130, 143, 129.
"""
from __future__ import annotations

import argparse
import contextlib
import fcntl
import json
import os
import signal
import stat
import sys
import threading
import uuid
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.experiment import cli_options, paths, runner
from seat_toolkit.experiment.spec import Spec, load_spec

FIRST_COLS = ["id", "label", "status", "seat", "controller", "transport", "duration", "seed", "speed",
              "driver_mass", "road", "drum_freq", "config"]
LAST_COLS = ["wall_s", "exit_code", "plant_version", "error", "csv"]
#: the lock file of an output folder: held (``flock``) by the sweep writing the folder, which writes its pid
LOCK_NAME = "sweep.lock"
#: the files a sweep writes in its folder; each must be absent or a regular file (a link, folder, device or
#: FIFO of one of these names is refused, never replaced or followed)
OUTPUT_NAMES = ("runs.jsonl", "results.csv", "results.parquet", LOCK_NAME)
#: the signals that stop a sweep cleanly, exit status 128 + the signal's number
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
#: on a stop, how long the Dask scheduler gets to pass the stop on to its workers, and the client to close, s
#: (a dead scheduler must not hold the stop)
REMOTE_STOP_TIMEOUT_S = 5.0


class SweepBusy(RuntimeError):
    """Another sweep holds the output folder's lock (the message names its pid), or the lock is not a file."""


class Interrupted(BaseException):
    """A stop signal (:data:`STOP_SIGNALS`) arrived; ``signum`` is its number."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


_SIG = {"held": 0, "pending": None}


def _on_signal(signum, frame):  # noqa: ARG001 - signal handler signature
    """The first stop signal raises :class:`Interrupted` (later ones are ignored: the clean-up runs once),
    at once or, inside :func:`_signals_held`, when that block ends."""
    for s in STOP_SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    if _SIG["held"]:
        _SIG["pending"] = signum
        return
    raise Interrupted(signum)


@contextlib.contextmanager
def _signals_held():
    """A block a stop signal does not cut short (a journal line is written whole)."""
    _SIG["held"] += 1
    try:
        yield
    finally:
        _SIG["held"] -= 1
    if not _SIG["held"] and _SIG["pending"] is not None:
        raise Interrupted(_SIG["pending"])


def outputs_problem(out_dir) -> str | None:
    """One line naming an output name of :data:`OUTPUT_NAMES` in ``out_dir`` that is a link, folder, FIFO or device
    (``-o DIR: NAME is ... not a regular file: not replaced``: the toolkit's one check,
    :func:`seat_toolkit.files.refusal`), or None; a name that cannot be examined (no search permission on
    ``out_dir``) as ``-o DIR: NAME: REASON``."""
    return cli_options.files_problem(OUTPUT_NAMES)(out_dir)


@contextlib.contextmanager
def folder_lock(out_dir: Path):
    """Hold the lock of the output folder ``out_dir`` (``flock`` of :data:`LOCK_NAME`, which then holds this
    process's pid) for the block; :class:`SweepBusy` if another sweep holds it."""
    path = out_dir / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC | os.O_NONBLOCK, 0o644)
    except OSError as e:
        raise SweepBusy(f"-o {out_dir}: cannot open the lock file {LOCK_NAME} ({e.strerror}; it must be a "
                        f"regular file)") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise SweepBusy(f"-o {out_dir}: {LOCK_NAME} is not a regular file")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            pid = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise SweepBusy(f"-o {out_dir}: another sweep (pid {pid}) is writing this folder (it holds {path}); "
                            f"wait for it or choose another -o") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)


class LocalPool:
    """The runs of a sweep on this machine: ``workers`` threads of this process, each running one task at a
    time (a task spends its time waiting for its plant process; reading the record and the metrics are
    NumPy). No scheduler: Dask's bookkeeping costs about 3 ms of CPU per task, 5-8 % of a 60 s plant run,
    plus its import and cluster start (``tools/bench sweep``). Same tasks and rows as on a Dask cluster."""

    def __init__(self, workers: int):
        from concurrent.futures import ThreadPoolExecutor

        self.workers = workers
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="seat-run")

    def submit(self, fn, *args, key=None, pure=None):  # noqa: ARG002 - the Dask Client's signature
        """Run ``fn(*args)`` on a free thread; a :class:`concurrent.futures.Future`."""
        return self._pool.submit(fn, *args)

    def close(self):
        """Wait for the running tasks; drop the queued ones."""
        self._pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None):
    """Where the runs go: a ``distributed.Client`` connected to ``scheduler`` if given, else a
    :class:`LocalPool` of ``workers`` threads (default: CPU count) on this machine; closed on exit."""
    if scheduler:
        from dask.distributed import Client

        client = Client(scheduler, timeout="30s")
        try:
            yield client
        except BaseException:               # a stop: a scheduler that does not answer must not hold it
            with contextlib.suppress(Exception):
                client.close(timeout=REMOTE_STOP_TIMEOUT_S)
            raise
        client.close()
        return
    pool = LocalPool(workers or os.cpu_count() or 2)
    try:
        yield pool
    finally:
        pool.close()


def read_journal(path: Path, warn: str | None = None) -> dict:
    """Latest row per run id from a ``runs.jsonl`` journal, read as bytes.

    A line that is not a UTF-8 JSON object (a torn last line after a crash, a damaged byte) is skipped; with
    ``warn`` (the tool's name) each such line is named on stderr in one line (``PROG: warning: FILE:LINE: ...``),
    and its run, having no row, is run again."""
    rows = {}
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        return rows
    for n, raw in enumerate(data.split(b"\n"), 1):
        if not raw.strip():
            continue
        try:
            r = json.loads(raw.decode("utf-8"))
        except ValueError:              # UnicodeDecodeError is a ValueError
            r = None
        if isinstance(r, dict) and "id" in r:
            rows[r["id"]] = r
        elif warn:
            print(f"{warn}: warning: {path}:{n}: torn or damaged journal line skipped (not a UTF-8 JSON row); "
                  f"its run is run again", file=sys.stderr)
    return rows


def cut_torn_tail(path: Path) -> None:
    """Cut a torn last line (no newline: a crash while appending) off the journal ``path``, so that the next
    row starts on a line of its own (the fragment has no row to lose: its run is run again)."""
    try:
        with open(path, "r+b") as f:
            data = f.read()
            if data and not data.endswith(b"\n"):
                f.truncate(data.rfind(b"\n") + 1)
    except FileNotFoundError:
        pass


def _append(f, row: dict) -> None:
    """One journal line, handed to the OS at once (a crash of this process loses nothing; the file is
    fsynced once at the end of the batch, not per run)."""
    f.write(json.dumps(row, sort_keys=True, allow_nan=True) + "\n")
    f.flush()


def columns_of(rows: list) -> list:
    """Stable column order: identity/parameters, set.* keys, metrics, bookkeeping."""
    from seat_toolkit.analysis.metrics import METRICS

    present = set().union(*[r.keys() for r in rows]) if rows else set()
    cols = [c for c in FIRST_COLS if c in present]
    cols += sorted(c for c in present if c.startswith("set."))
    cols += [c for c in METRICS if c in present]
    cols += sorted(present - set(cols) - set(LAST_COLS))
    cols += [c for c in LAST_COLS if c in present]
    return cols


def parquet_types(rows: list, cols: list) -> dict:
    """The Arrow type of each column of the results table: int64 if all its values are ints, float64 if they
    are numbers with at least one float, null if all are None, else string (of ``str(value)``, as in the CSV)."""
    import pyarrow as pa

    types = {}
    for c in cols:
        kinds = {type(v) for r in rows if (v := r.get(c)) is not None}
        types[c] = (pa.null() if not kinds else pa.int64() if kinds == {int}
                    else pa.float64() if kinds <= {int, float} else pa.string())
    return types


def write_table(rows: list, out_dir: Path) -> tuple:
    """Write ``results.csv`` and ``results.parquet`` atomically (a temporary file of this process + rename);
    return the paths.

    The Parquet table is the CSV read back by pyarrow's CSV reader with the types of :func:`parquet_types`
    (an empty cell is null; a float's text is its shortest round-trip repr, so it reads back bit for bit): one
    table in two encodings, and no conversion of Python objects, whose first use makes pyarrow import pandas
    (0.2-0.4 s CPU, more than the plant's CPU of a dozen runs; RESULTS.md 2.1)."""
    import csv

    import pyarrow.csv as pa_csv
    import pyarrow.parquet as pq

    cols = columns_of(rows)
    csv_path, pq_path = out_dir / "results.csv", out_dir / "results.parquet"

    def w_csv(tmp: Path) -> None:
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
            w.writeheader()
            for r in rows:
                w.writerow({c: ("" if r.get(c) is None else r.get(c)) for c in cols})

    files.write_with(csv_path, w_csv, mode=None)
    convert = pa_csv.ConvertOptions(column_types=parquet_types(rows, cols), null_values=[""],
                                    strings_can_be_null=True, quoted_strings_can_be_null=True)
    table = pa_csv.read_csv(csv_path, parse_options=pa_csv.ParseOptions(newlines_in_values=True),
                            convert_options=convert)
    files.write_with(pq_path, lambda tmp: pq.write_table(table, tmp), mode=None)
    return csv_path, pq_path


def prefetch_imports(metrics: bool = True) -> threading.Thread:
    """Import, in a background thread, what the first finished run and the results table need (SciPy's
    signal package for the metrics, unless `metrics` is False because the runs' metrics are computed on a
    Dask cluster's workers; pyarrow's CSV and Parquet modules for the table):
    most of a CPU second that then overlaps the first simulations instead of stalling a worker thread after
    them. Start it once the runs are submitted (no other thread of this process is importing then)."""
    def work():
        try:
            import pyarrow.csv  # noqa: F401
            import pyarrow.parquet  # noqa: F401

            if metrics:
                from seat_toolkit.analysis import summary  # noqa: F401  (scipy.signal)
        except Exception:  # noqa: BLE001 - only a head start; the real imports report any error
            pass

    t = threading.Thread(target=work, name="seat-sweep-prefetch", daemon=True)
    t.start()
    return t


def run_batch(client, items, journal: Path, plant: str, keep_dir: str | None = None,
              skip_s: float = 0.0, bar=None, desc: str = "sweep", analyse=None) -> dict:
    """Run ``items`` (a list of ``(Run, id)``) on ``client``; runs with an ``ok`` row in ``journal`` are skipped.

    Every finished run is appended to the journal at once (so an interrupted batch resumes where it
    stopped); a torn last line of the journal (a crash) is cut off first, and its run, like that of any
    damaged line (named on stderr), is run again. With ``bar`` a failed run is named on stderr in one line
    (``<desc>: run <label> failed: ...``). A run whose worker was lost while it ran (or held it) is run
    again by the scheduler; such runs are named on stderr in one line,
    ``<desc>: retried after a lost worker: <label>; ...``. On an exception in this thread (a stop signal:
    :class:`Interrupted`, ``KeyboardInterrupt``) the plants of a :class:`LocalPool` are killed
    (:func:`seat_toolkit.experiment.runner.stop_children`) and the runs that finished are journalled; on a Dask
    client an :class:`Interrupted` has every worker kill its plants (:func:`stop_remote`; why it did not reach
    them, if so, in the exception's ``remote``); the exception goes on. The stop reaches this batch's runs only:
    each task carries the batch's stop token (``runner.execute(..., stop_token=)``), and the stop is that
    token's, so that another sweep on the same workers (or in this process) runs on. ``analyse``: the figures of each run's
    record instead of the sweep's metrics (:func:`seat_toolkit.experiment.runner.execute`), one callable for
    every run or a dict ``{id: callable}`` (the seat bench's runs differ in what they measure). Returns
    ``{id: row}`` for all items.
    """
    done = {k: v for k, v in read_journal(journal, warn=desc).items() if v.get("status") == "ok"}
    results = {i: done[i] for _, i in items if i in done}
    todo, seen = [], set()
    for r, i in items:
        if i not in done and i not in seen:
            seen.add(i)
            todo.append((r, i))
    if bar is not None and len(results):
        bar.update(len({i for _, i in items if i in results}))
    if not todo:
        return results
    if isinstance(client, LocalPool):
        from concurrent.futures import as_completed
    else:
        from dask.distributed import as_completed

    token = uuid.uuid4().hex                    # this batch's stop token: a stop reaches its runs only
    runner.allow_runs()                         # a stop of every run of this process (token None) is lifted
    if not isinstance(client, LocalPool):       # workers a stop of every run left stopping start plants again
        client.run(runner.allow_runs, on_error="ignore")   # a worker that fails here fails its runs too
    cut_torn_tail(journal)
    futs, logged = {}, set()
    with open(journal, "a") as jf:
        try:
            for r, i in todo:
                fn = analyse.get(i) if isinstance(analyse, dict) else analyse
                f = client.submit(runner.execute, r, i, plant, keep_dir, skip_s, None, fn, token, key=f"run-{i}",
                                  pure=False)
                futs[f] = (r, i)
            prefetch_imports(metrics=isinstance(client, LocalPool))
            for f in as_completed(list(futs)):
                _record(f, futs[f], results, logged, jf, bar, desc)
        except BaseException as e:
            if isinstance(client, LocalPool):
                _stop_local(futs, results, logged, jf, bar, desc, token)
            elif isinstance(e, Interrupted):
                e.remote = stop_remote(client, token)
            raise
        finally:
            os.fsync(jf.fileno())
            if isinstance(client, LocalPool):   # every task has ended: the token's stop is forgotten
                runner.allow_runs(token)
    retried = [] if isinstance(client, LocalPool) else retried_runs(client, {f.key: r for f, (r, _) in futs.items()})
    if retried:
        print(f"{desc}: retried after a lost worker: " + "; ".join(r.label() for r in retried), file=sys.stderr)
    return results


def _record(f, run_id: tuple, results: dict, logged: set, jf, bar, desc: str) -> None:
    """Journal the finished future ``f`` of ``run_id = (Run, id)`` (a failure also as one line on stderr)."""
    r, i = run_id
    try:
        row = f.result()
    except runner.Stopped:
        return
    except Exception as e:  # noqa: BLE001 - worker lost etc.: record, keep going
        row = {"id": i, "label": r.label(), **dict(r.params), "status": "failed",
               "error": f"task: {type(e).__name__}: {e}"}
    results[i] = row
    with _signals_held():
        _append(jf, row)
        logged.add(i)
    if bar is not None:
        bar.update(1)
        if row.get("status") != "ok":
            bar.write(f"{desc}: run {r.label()} failed: {str(row.get('error', ''))[:300]}", file=sys.stderr)


def _stop_local(futs: dict, results: dict, logged: set, jf, bar, desc: str, token: str | None = None) -> None:
    """After a stop: kill the running plants of the batch's stop token `token` (None: every plant of this
    process), drop the queued runs, wait for the running tasks (each removes its temporary folder) and journal
    those that finished."""
    from concurrent.futures import wait

    runner.stop_children(token)
    for f in futs:
        f.cancel()
    wait(list(futs))
    for f, run_id in futs.items():
        if not f.cancelled() and run_id[1] not in logged:
            _record(f, run_id, results, logged, jf, bar, desc)


def stop_remote(client, token: str | None = None) -> str | None:
    """After a stop: every worker of the Dask ``client``'s scheduler kills the plants of the batch's stop token
    `token` (None: all its plants) and starts no new one of it
    (:func:`seat_toolkit.experiment.runner.stop_children` on each, ``Client.run``), within
    :data:`REMOTE_STOP_TIMEOUT_S`; the queued runs go when the client closes. Returns None, or why the stop did
    not reach the workers (one phrase)."""
    try:
        answers = client.run(runner.stop_children, token, on_error="return", callback_timeout=REMOTE_STOP_TIMEOUT_S)
    except Exception as e:  # noqa: BLE001 - a dead or slow scheduler: say so, the local stop goes on
        return f"the scheduler did not answer within {REMOTE_STOP_TIMEOUT_S:g} s, {type(e).__name__}"
    failed = sorted(w for w, a in answers.items() if isinstance(a, BaseException))
    return f"workers {', '.join(failed)} did not answer the stop" if failed else None


def retried_runs(client, runs_by_key: dict) -> list:
    """The runs (values of ``runs_by_key``, in its order) the scheduler started again because the worker
    that ran or held them was lost (its ``suspicious`` count). Their futures must still be held."""
    def suspicious(dask_scheduler, keys):  # runs on the scheduler (pickled by value, no import needed there)
        return [k for k in keys if k in dask_scheduler.tasks and dask_scheduler.tasks[k].suspicious > 0]

    try:
        keys = set(client.run_on_scheduler(suspicious, keys=list(runs_by_key)))
    except Exception as e:  # noqa: BLE001 - the report is best effort; the runs themselves are recorded
        print(f"retried runs unknown: the scheduler did not answer ({type(e).__name__}: {e})", file=sys.stderr)
        return []
    return [r for k, r in runs_by_key.items() if k in keys]


def run_sweep(spec: Spec, out_dir, client=None, scheduler: str | None = None, workers: int | None = None,
              plant: str | None = None, progress: bool = True,
              desc: str = "sweep") -> list:
    """Run every run of ``spec`` (skipping journalled ``ok`` runs); return rows in spec order.

    Parameters
    ----------
    spec : Spec
        Parsed sweep spec.
    out_dir : path
        Output folder (created); see the module docstring for its contents.
    client : distributed.Client or LocalPool, optional
        Use this client; otherwise one is made by :func:`dask_client` (``scheduler``/``workers``).
    plant : str, optional
        ``roller_plant`` path, which must exist on every worker (the SIL transports run the SIL with the
        binaries of its build).
    """
    from tqdm import tqdm

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with folder_lock(out_dir):
        plant = str(plant or paths.plant_path())
        salt = paths.file_sha256(plant)
        items = [(r, r.run_id(salt)) for r in spec.runs]
        journal = out_dir / "runs.jsonl"
        keep_dir = str((out_dir / "runs").resolve()) if spec.keep_csv else None
        bar = tqdm(total=len(items), desc=desc, unit="run", disable=not progress, file=sys.stderr,
                   dynamic_ncols=True)
        try:
            done = {k for k, v in read_journal(journal).items() if v.get("status") == "ok"}
            if all(i in done for _, i in items):
                results = run_batch(None, items, journal, plant, keep_dir, spec.skip_s, bar, desc)
            else:
                with (contextlib.nullcontext(client) if client is not None else dask_client(scheduler, workers)) as cl:
                    results = run_batch(cl, items, journal, plant, keep_dir, spec.skip_s, bar, desc)
        finally:
            bar.close()
        rows = [results[i] for _, i in items]
        write_table(rows, out_dir)
    return rows


def run_stoppable(tool: str, body, argv) -> int:
    """Run a tool's ``body(argv)`` with :data:`STOP_SIGNALS` stopping it cleanly; returns its exit status.

    A stop signal raises :class:`Interrupted` in this (the main) thread: the runner kills the plants it started,
    the finished runs stay journalled, temporary files go with the ``finally`` blocks; then one line on stderr and
    exit 128 + the signal's number (130 SIGINT, 143 SIGTERM, 129 SIGHUP). A :class:`SweepBusy` (another process
    holds an output folder) is one line and exit 2.
    """
    for sig in STOP_SIGNALS:
        signal.signal(sig, _on_signal)
    try:
        return body(argv)
    except Interrupted as e:
        where = f" in {Path(e.out) / 'runs.jsonl'}" if getattr(e, "out", None) else ""
        remote = getattr(e, "remote", None)
        killed = (f"the stop did not reach every worker ({remote}: their plants may run on)" if remote
                  else "the plant runs killed")
        sys.stderr.write(f"{tool}: stopped by {signal.Signals(e.signum).name}: {killed}, the "
                         f"finished runs journalled{where} (the same command resumes)\n")
        return 128 + e.signum
    except SweepBusy as e:
        sys.stderr.write(f"{tool}: {e}\n")
        return 2


def main(argv=None) -> int:
    return run_stoppable("tools/sweep", _main, argv)


def _main(argv) -> int:
    ap = cli_options.Parser(prog="tools/sweep", description=__doc__.split("\n\n")[0],
                 epilog="exit codes:\n"
                        "  0   all runs ok, or some failed (each named on stderr as it fails)\n"
                        "  1   every run failed\n"
                        "  2   bad spec or arguments (one line naming the file, line and field; nothing written),\n"
                        "      or DIR held by another sweep (one line naming its pid)\n"
                        "  130/143/129  stopped by SIGINT/SIGTERM/SIGHUP: the plants killed, the finished runs\n"
                        "      journalled, the temporary files removed (the same command resumes)\n"
                        "In DIR a sweep writes only regular files (temporary name + rename): an output name that\n"
                        "is a symbolic link, folder, FIFO or device is refused, not followed or replaced.",
                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec", help="sweep spec (TOML), format in analysis/src/seat_toolkit/experiment/spec.py")
    cli_options.add_shared(ap, out_help="output folder (results.csv/.parquet, runs.jsonl, sweep.lock)")
    a, spec, status = cli_options.parse_checked(ap, argv, load_spec, out_check=outputs_problem)
    if status is not None:
        return status
    plant = cli_options.plant_of(a)
    try:
        rows = run_sweep(spec, a.out, scheduler=a.scheduler, workers=a.workers, plant=plant,
                         progress=not a.no_progress)
    except SweepBusy as e:
        return ap.fail(e)
    except Interrupted as e:
        e.out = a.out
        raise
    bad = [r for r in rows if r.get("status") != "ok"]
    print(f"tools/sweep: {len(rows) - len(bad)}/{len(rows)} runs ok -> {Path(a.out) / 'results.csv'}")
    if rows and len(bad) == len(rows):
        print(f"tools/sweep: every run failed (first: {str(bad[0].get('error', ''))[:200]})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
