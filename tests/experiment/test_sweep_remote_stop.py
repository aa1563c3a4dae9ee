"""A stop of ``tools/sweep --scheduler`` reaches the plants on the scheduler's workers (a stand-in plant: no build).

A ``distributed.LocalCluster`` (one worker process, one thread) takes a sweep of two runs whose stand-in
``roller_plant`` never ends on its own (it sleeps 600 s). Once the first run's plant is seen under the worker
process (psutil: an event, not a sleep), tools/sweep gets SIGTERM: it exits 143 with its one line, and within a
bounded wait no ``roller_plant`` remains under the worker (before, it ran on for its 600 s); the queued run never
starts a plant. A second sweep on the same cluster then runs again (the workers' stop is lifted). And a scheduler
that no longer answers (SIGSTOP) does not hold the stop: exit 143 with the one line saying that the stop did not
reach the workers.

Two sweeps on one cluster (one worker process, two threads): sweep A's plant and sweep B's first plant run, B's
second run waits for a thread. SIGTERM of A exits 143 with its one line and kills A's plant only: B's plant runs on
(the same process) and B's second run starts its plant in the thread A freed (a stop refuses its own sweep's
runs only); SIGTERM of B then kills B's plants."""
from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

TOP = Path(__file__).resolve().parents[2]
SWEEP = TOP / "tools" / "sweep"
DASK = str(Path(sys.executable).with_name("dask"))
WAIT_S = 120.0  # an upper bound only: each wait ends as soon as its condition holds
#: records its pid, then runs until killed (seat sas) or fails at once (seat ps: the second sweep's quick run)
STAND_IN = """#!/bin/sh
echo $$ >> "{pids}"
seat=""
while [ $# -gt 0 ]; do case "$1" in --seat) seat=$2;; esac; shift; done
if [ "$seat" = ps ]; then echo "roller_plant: error: stand-in" >&2; exit 2; fi
sleep 600
"""


def _plants(worker_pid: int) -> list:
    """The live (not yet reaped, not zombie) stand-in plants under the worker process."""
    out = []
    for c in psutil.Process(worker_pid).children(recursive=True):
        with contextlib.suppress(psutil.NoSuchProcess):
            if c.name() == "roller_plant" and c.status() != psutil.STATUS_ZOMBIE:
                out.append(c)
    return out


def _stand_in(d: Path) -> tuple:
    """The stand-in plant in `d`, its pid file and a spec of two runs (seat sas: each runs until killed)."""
    pids, plant = d / "pids", d / "roller_plant"
    plant.write_text(STAND_IN.format(pids=pids))
    os.chmod(plant, 0o755)
    (d / "s.toml").write_text('[fixed]\nseat = "sas"\nduration = 600\n[vary]\nseed = [1, 2]\n')
    return plant, pids, d / "s.toml"


def _kill_plants(pids: Path) -> None:
    for pid in (pids.read_text().split() if pids.exists() else []):
        with contextlib.suppress(ProcessLookupError):
            os.killpg(int(pid), signal.SIGKILL)


def _wait(cond, what: str, proc=None) -> None:
    t_end = time.monotonic() + WAIT_S
    while not cond():
        assert proc is None or proc.poll() is None, proc.communicate()
        assert time.monotonic() < t_end, f"not within {WAIT_S:g} s: {what}"
        time.sleep(0.05)


@contextlib.contextmanager
def _local_cluster(tmp_path, threads: int):
    """A LocalCluster of one worker process whose scratch (the scheduler's and the worker's) is under tmp_path."""
    import dask
    from distributed import Client, LocalCluster

    scratch = tmp_path / "dask-scratch"
    scratch.mkdir()
    with dask.config.set({"temporary-directory": str(scratch)}), \
            LocalCluster(n_workers=1, threads_per_worker=threads, processes=True, dashboard_address=None,
                         local_directory=str(scratch)) as lc, Client(lc) as client:
        (worker_pid,) = client.run(os.getpid).values()
        yield lc.scheduler_address, worker_pid


@pytest.fixture
def cluster(tmp_path):
    with _local_cluster(tmp_path, 1) as c:
        yield c


def test_sigterm_stops_the_plants_on_the_workers(tmp_path, cluster):
    address, worker_pid = cluster
    plant, pids, spec = _stand_in(tmp_path)
    argv = [str(SWEEP), str(spec), "-o", str(tmp_path / "out"), "--scheduler", address, "--plant", str(plant),
            "--no-progress"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait(lambda: _plants(worker_pid), "the first run's plant under the worker", proc)
        line = _sigterm(proc)
        assert line.startswith("tools/sweep: stopped by SIGTERM: the plant runs killed, the finished runs "
                               "journalled in "), line
        _wait(lambda: not _plants(worker_pid), "no roller_plant left under the worker")
        assert len(pids.read_text().split()) == 1, "the queued run started a plant after the stop"
        assert not (tmp_path / "out" / "runs.jsonl").read_text().strip(), "a killed run journalled"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        _kill_plants(pids)

    # the same cluster takes the next sweep: its workers start plants again
    (tmp_path / "s2.toml").write_text('[fixed]\nseat = "ps"\nduration = 2\n')
    p = subprocess.run([*argv[:1], str(tmp_path / "s2.toml"), *argv[2:3], str(tmp_path / "out2"), *argv[4:]],
                       capture_output=True, text=True, timeout=WAIT_S)
    assert p.returncode == 1 and "roller_plant: error: stand-in" in p.stderr, (p.returncode, p.stdout, p.stderr)
    assert len(pids.read_text().split()) == 2


def _kill_tree(proc) -> None:
    with contextlib.suppress(psutil.NoSuchProcess):
        procs = psutil.Process(proc.pid).children(recursive=True) + [psutil.Process(proc.pid)]
        for q in procs:
            with contextlib.suppress(psutil.NoSuchProcess):
                q.kill()
    proc.wait(timeout=WAIT_S)


def test_a_scheduler_that_does_not_answer_does_not_hold_the_stop(tmp_path):
    plant, pids, spec = _stand_in(tmp_path)
    sfile, log = tmp_path / "scheduler.json", open(tmp_path / "dask.log", "w")
    scratch = tmp_path / "dask-scratch"          # the scheduler's and the worker's, not the machine's TMPDIR
    scratch.mkdir()
    env = dict(os.environ, TMPDIR=str(scratch), DASK_TEMPORARY_DIRECTORY=str(scratch))
    procs = [subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(sfile)], stdout=log, stderr=log, start_new_session=True,
                              env=env)]
    sweep = None
    try:
        _wait(lambda: sfile.exists() and json.loads(sfile.read_text() or "{}").get("address"), "the scheduler file")
        address = json.loads(sfile.read_text())["address"]
        procs.append(subprocess.Popen([DASK, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                       "--local-directory", str(scratch)],
                                      stdout=log, stderr=log, start_new_session=True, env=env))
        sweep = subprocess.Popen([str(SWEEP), str(spec), "-o", str(tmp_path / "out"), "--scheduler", address,
                                  "--plant", str(plant), "--no-progress"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        _wait(lambda: _plants(procs[1].pid), "the first run's plant under the worker", sweep)
        os.kill(procs[0].pid, signal.SIGSTOP)
        line = _sigterm(sweep)
        assert line.startswith("tools/sweep: stopped by SIGTERM: the stop did not reach every worker (the "
                               "scheduler did not answer within 5 s, "), line
        assert line.endswith("their plants may run on), the finished runs journalled in "
                             f"{tmp_path / 'out' / 'runs.jsonl'} (the same command resumes)"), line
    finally:
        if sweep is not None and sweep.poll() is None:
            sweep.kill()
            sweep.communicate()
        with contextlib.suppress(ProcessLookupError):
            os.kill(procs[0].pid, signal.SIGCONT)
        for p in reversed(procs):
            _kill_tree(p)
        _kill_plants(pids)
        log.close()


@pytest.fixture
def cluster2(tmp_path):
    with _local_cluster(tmp_path, 2) as c:
        yield c


def _pids(path: Path) -> list:
    return [int(x) for x in path.read_text().split()] if path.exists() else []


def _sweep(d: Path, address: str, seeds: str):
    """tools/sweep of the stand-in plant in `d` (its own pid file), runs of the seeds `seeds`, on `address`."""
    d.mkdir()
    plant, pids, spec = _stand_in(d)
    spec.write_text(f'[fixed]\nseat = "sas"\nduration = 600\n[vary]\nseed = [{seeds}]\n')
    argv = [str(SWEEP), str(spec), "-o", str(d / "out"), "--scheduler", address, "--plant", str(plant), "--no-progress"]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True), pids


def _alive(q: psutil.Process) -> bool:
    """Whether `q` (this very process: its start time is checked, no reused pid) runs and is not a zombie."""
    with contextlib.suppress(psutil.NoSuchProcess):
        return q.is_running() and q.status() != psutil.STATUS_ZOMBIE
    return False


def _sigterm(proc, what: str = "the sweep") -> str:
    """SIGTERM to the sweep `proc`: it exits 143 with one line on stderr (no traceback), returned."""
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=WAIT_S)
    assert proc.returncode == 128 + signal.SIGTERM, (what, proc.returncode, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, (what, err)
    return lines[0]


def test_a_stop_of_one_sweep_leaves_the_other_sweeps_plants_running(tmp_path, cluster2):
    address, worker_pid = cluster2
    sweeps = []
    try:
        a, a_pids = _sweep(tmp_path / "a", address, "1")
        sweeps.append((a, a_pids))
        _wait(lambda: _pids(a_pids) and any(q.pid in _pids(a_pids) for q in _plants(worker_pid)), "A's plant", a)
        b, b_pids = _sweep(tmp_path / "b", address, "1, 2")
        sweeps.append((b, b_pids))
        _wait(lambda: _pids(b_pids) and any(q.pid in _pids(b_pids) for q in _plants(worker_pid)), "B's plant", b)
        (a_plant,), (b_plant,) = [psutil.Process(x) for x in _pids(a_pids)], [psutil.Process(x) for x in _pids(b_pids)]

        killed = "tools/sweep: stopped by SIGTERM: the plant runs killed"
        assert _sigterm(a, "sweep A").startswith(killed)   # A's stop_children ran on the worker before A exits
        _wait(lambda: not _alive(a_plant), "A's plant gone")
        _wait(lambda: len(_pids(b_pids)) == 2, "B's second run's plant in the thread A freed", b)
        assert b.poll() is None and _alive(b_plant), "B's plant was stopped"
        assert len(_pids(a_pids)) == 1 and not (tmp_path / "a" / "out" / "runs.jsonl").read_text().strip()
        b_plants = [psutil.Process(x) for x in _pids(b_pids)]

        assert _sigterm(b, "sweep B").startswith(killed)
        _wait(lambda: not any(_alive(q) for q in b_plants), "B's plants gone")
        assert not _plants(worker_pid) and not (tmp_path / "b" / "out" / "runs.jsonl").read_text().strip()
    finally:
        for proc, pids in sweeps:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
            _kill_plants(pids)
