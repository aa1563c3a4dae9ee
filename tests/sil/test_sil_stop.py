"""The SIL's process registry (seat_toolkit.sil.procs) under runner.stop_children, from another thread (no build).

A run's thread starts a child (``sh`` running ``timeout 600 sleep 600``: ``timeout`` makes its own process group,
as in tools/vcan_vm's host path) and waits for it. Once psutil sees the ``sleep`` (an event, not a sleep), the main
thread calls runner.stop_children: the thread's wait ends with SIGKILL, the thread knows its child was stopped,
no process of the child's session is left, and a new SIL start is refused (procs.Stopped) until runner.allow_runs;
after it a child starts and ends normally, its thread not marked as stopped.

With stop tokens (a sweep batch's, procs.stop_token around a run): two threads' children under tokens A and B;
runner.stop_children(A) kills A's child only (B's runs on, the same process) and refuses A's starts, not B's; the
stopped tokens are bounded (the oldest forgotten)."""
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


def test_a_token_stop_kills_that_tokens_children_only():
    got = {}

    def run(token):
        try:
            with procs.stop_token(token):
                got[token] = procs.start(["sleep", "600"])
            got[token + ".rc"] = procs.wait(got[token], timeout=WAIT_S)
            got[token + ".stopped"] = procs.stopped_here()
        finally:
            procs.stop_all()

    threads = {tok: threading.Thread(target=run, args=(tok,)) for tok in ("a", "b")}
    try:
        for t in threads.values():
            t.start()
        _wait_for(lambda: "a" in got and "b" in got, "both children")
        b_child = psutil.Process(got["b"].pid)
        assert runner.stop_children("a") == 1
        threads["a"].join(WAIT_S)
        assert got["a.rc"] == -signal.SIGKILL and got["a.stopped"], got
        assert b_child.is_running() and b_child.status() != psutil.STATUS_ZOMBIE and "b.rc" not in got
        with procs.stop_token("a"), pytest.raises(procs.Stopped):
            procs.start(["true"])
        with procs.stop_token("b"):
            p = procs.start(["sh", "-c", "exit 3"])
        assert procs.wait(p, timeout=WAIT_S) == 3
        assert runner.stop_children("b") == 1
        threads["b"].join(WAIT_S)
        assert got["b.rc"] == -signal.SIGKILL and got["b.stopped"], got
    finally:
        procs.stop_registered("b")
        for t in threads.values():
            t.join(WAIT_S)
        runner.allow_runs("a")
        runner.allow_runs("b")
    p = procs.start(["sh", "-c", "exit 3"])      # no token: never refused by a token's stop
    try:
        assert procs.wait(p, timeout=WAIT_S) == 3
    finally:
        procs.stop_all()


def test_the_stopped_tokens_are_bounded():
    flags = procs.StopFlags()
    n = flags.MAX_TOKENS + 5
    for i in range(n):
        flags.stop(f"t{i}")
    assert len(flags.tokens) == flags.MAX_TOKENS
    assert not any(flags.stopped(f"t{i}") for i in range(5)) and all(flags.stopped(f"t{i}") for i in range(5, n))
    assert not flags.stopped(None) and not flags.stopped("other")
    flags.stop(None)
    assert flags.stopped(None) and flags.stopped("other")
    flags.allow(None)
    assert not flags.stopped("other") and flags.stopped(f"t{n - 1}")
