"""The SIL's process registry (seat_toolkit.sil.procs) under runner.stop_children, from another thread (no build).

A run's thread starts a child (``sh`` running ``timeout 600 sleep 600``: ``timeout`` makes its own process group,
as in tools/vcan_vm's host path) and waits for it. Once psutil sees the ``sleep`` (an event, not a sleep), the main
thread calls runner.stop_children: the thread's wait ends with SIGKILL, the thread knows its child was stopped,
no process of the child's session is left, and a new SIL start is refused (procs.Stopped) until runner.allow_runs;
after it a child starts and ends normally, its thread not marked as stopped."""
import contextlib
import os
import signal
import threading
import time

import psutil
import pytest

from seat_toolkit.experiment import runner
from seat_toolkit.sil import procs

WAIT_S = 60.0   # an upper bound only: each wait ends as soon as its condition holds


def _wait_for(cond, what: str):
    t_end = time.monotonic() + WAIT_S
    while not cond():
        assert time.monotonic() < t_end, what
        time.sleep(0.02)


def _sleeps_under(pid: int) -> list:
    with contextlib.suppress(psutil.Error):
        return [q for q in psutil.Process(pid).children(recursive=True) if q.name() == "sleep"]
    return []


def test_stop_children_kills_a_sil_child_of_another_thread_and_refuses_new_ones():
    got = {}

    def run():   # a SIL run's thread: start, wait, then clean up as sil.cli does
        try:
            got["p"] = procs.start(["sh", "-c", "timeout 600 sleep 600; exit 3"])
            got["rc"] = procs.wait(got["p"], timeout=WAIT_S)
            got["stopped"] = procs.stopped_here()
        finally:
            procs.stop_all()

    t = threading.Thread(target=run)
    try:
        t.start()
        _wait_for(lambda: "p" in got and _sleeps_under(got["p"].pid), "the child's sleep")
        sleep = _sleeps_under(got["p"].pid)[0]
        assert os.getpgid(sleep.pid) != got["p"].pid, "timeout made no group of its own"
        assert runner.stop_children() >= 1
        t.join(WAIT_S)
        assert not t.is_alive()
        assert got["rc"] == -signal.SIGKILL and got["stopped"], got
        gone, alive = psutil.wait_procs([sleep], timeout=WAIT_S)     # reparented: reaped by init
        assert not alive, "the sleep in timeout's own process group survived the stop"
        with pytest.raises(procs.Stopped):
            procs.start(["true"])
    finally:
        runner.allow_runs()
        if t.is_alive():
            procs.stop_registered()
            t.join(WAIT_S)
            runner.allow_runs()
    p = procs.start(["sh", "-c", "exit 3"])      # allowed again, and not marked as stopped
    try:
        assert procs.wait(p, timeout=WAIT_S) == 3 and not procs.stopped_here()
    finally:
        procs.stop_all()
