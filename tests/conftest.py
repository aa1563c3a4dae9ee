"""pytest set-up shared by every test folder.

Each pytest process gets its own base temporary folder (a fresh ``pytest-*`` under ``$TMPDIR``), removed when
the process ends. pytest's default base, ``$TMPDIR/pytest-of-$USER``, is shared by every pytest process of the
user; with ``tmp_path_retention_policy = none`` two concurrent processes (ctest -j2 runs several pytest-based
tests at once) delete each other's folders.
"""
import hashlib
import os
import shutil
import tempfile
import time
from pathlib import Path

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    if config.option.basetemp is None:
        config._seat_own_basetemp = tempfile.mkdtemp(prefix="pytest-")
        config.option.basetemp = config._seat_own_basetemp


def pytest_unconfigure(config):
    own = getattr(config, "_seat_own_basetemp", None)
    if own is not None:
        shutil.rmtree(own, ignore_errors=True)


def folder_state(d: Path) -> dict:
    """Every entry under ``d`` and what it is: a link's target, a folder, a FIFO (never opened) or a file's SHA-256.

    Two calls compare equal when nothing under ``d`` was created, removed, replaced or changed.
    """
    def state(p: Path):
        if p.is_symlink():
            return "link -> " + os.readlink(p)
        if p.is_dir():
            return "dir"
        if p.is_fifo():
            return "fifo"
        return hashlib.sha256(p.read_bytes()).hexdigest()
    return {str(p.relative_to(d)): state(p) for p in sorted(Path(d).rglob("*"))}


@pytest.fixture
def snapshot():
    """:func:`folder_state`, for the bad-input tests ("nothing created or changed")."""
    return folder_state


def process_alive(pid: int) -> bool:
    """True while a process with this pid exists (signal 0 probes without sending)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.fixture
def alive():
    """:func:`process_alive`, for the signal tests ("no plant left running")."""
    return process_alive


def signal_once_started(proc, pids: Path, sig, wait_s: float) -> tuple:
    """Send `sig` to `proc` once a stand-in plant has written its pid to `pids` (never after a fixed sleep:
    the wait ends as soon as the file has a pid; `wait_s` is an upper bound only); returns ``(stdout, stderr)``
    of the stopped process."""
    t_end = time.monotonic() + wait_s
    while not (pids.exists() and pids.read_text().strip()):
        assert proc.poll() is None and time.monotonic() < t_end, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(sig)
    return proc.communicate(timeout=wait_s)


@pytest.fixture
def signal_started():
    """:func:`signal_once_started`, for the signal tests."""
    return signal_once_started
