"""The SIL runner's child processes and host set-up: every child in its own process group, killed on any exit
path; LCM multicast on loopback; a free LCM port; the build tree of the binaries.

Every child is also in a process-wide registry, under the stop token of the thread that started it
(:func:`stop_token`: the sweep batch's, set by :mod:`seat_toolkit.experiment.runner` around a SIL run):
:func:`stop_registered` (called by :func:`seat_toolkit.experiment.runner.stop_children`, a sweep's stop) kills
those of one token, or all of them, from any thread (every process group of each child's session, SIGKILL) and
refuses new ones of that token (or every new one) until :func:`allow_starts`; the run whose child it killed
raises :class:`Stopped` (:func:`seat_toolkit.sil.cli.run`). A child
leaves the registry before its pid is freed (:func:`wait`, :func:`poll` see its exit without reaping it, then
reap), so that a stop never signals a reused pid."""
import collections
import contextlib
import ctypes
import os
import select
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time

from seat_toolkit.experiment import paths

LCM_GROUP = "239.255.76.67"

#: the Popen objects each thread started (each leads its own process group): a run's children are its
#: thread's, so that runs in parallel threads of one process (the sweep's local pool) stop only their own
_local = threading.local()
_ports_lock = threading.Lock()
_ports_given = set()  # LCM ports handed out by free_lcm_port in this process
#: every running child of every thread (not yet reaped) and the stop flag; both changed only under the lock,
#: so that no child starts after :func:`stop_registered` and none of its pids is freed while it signals
_LIVE: set = set()
_LIVE_LOCK = threading.Lock()


class Stopped(Exception):
    """The SIL run was not finished: :func:`stop_registered` killed one of its children or refused to start one."""


class StopFlags:
    """Which starts a stop refuses: every start (a stop without a token) or those of the stopped tokens (a batch's
    stop). The stopped tokens are bounded (the oldest of more than :attr:`MAX_TOKENS` forgotten: its batch is long
    over), so that a long-lived Dask worker keeps no growing state. Not locked itself: its owner's lock guards it."""

    #: the stopped tokens remembered at most (32-character hex tokens: a few tens of kB)
    MAX_TOKENS = 1024

    def __init__(self):
        self.all = False
        self.tokens = collections.OrderedDict()

    def stop(self, token=None) -> None:
        """Refuse the starts of `token` (None: every start)."""
        if token is None:
            self.all = True
            return
        self.tokens[token] = None
        self.tokens.move_to_end(token)
        while len(self.tokens) > self.MAX_TOKENS:
            self.tokens.popitem(last=False)

    def allow(self, token=None) -> None:
        """Lift the stop of `token` (None: the stop of every start; a stopped token stays stopped)."""
        if token is None:
            self.all = False
        else:
            self.tokens.pop(token, None)

    def stopped(self, token=None) -> bool:
        """Whether a start of `token` is refused."""
        return self.all or (token is not None and token in self.tokens)

    def reaches(self, stop_token, token) -> bool:
        """Whether a stop of `stop_token` (None: every child) reaches a child of `token`."""
        return stop_token is None or stop_token == token


_FLAGS = StopFlags()


@contextlib.contextmanager
def stop_token(token):
    """Within the block, the children this thread starts are registered under `token` (a sweep batch's, or None)."""
    before = getattr(_local, "token", None)
    _local.token = token
    try:
        yield
    finally:
        _local.token = before


def _children() -> list:
    """This thread's children."""
    if not hasattr(_local, "children"):
        _local.children = []
    return _local.children


def _prctl():
    """libc's prctl, looked up in the parent (no dynamic loading between fork and exec), or None."""
    try:
        return ctypes.CDLL("libc.so.6", use_errno=True).prctl
    except OSError:
        return None


_PRCTL = _prctl()


def _pdeathsig():
    """preexec_fn: SIGTERM the child when the thread that started it ends (Linux prctl PR_SET_PDEATHSIG)."""
    if _PRCTL is not None:
        _PRCTL(1, signal.SIGTERM)


def start(cmd, **kw):
    """Start a child in a new session (own process group) and remember it (as this thread's and in the
    registry, under this thread's :func:`stop_token`); after a :func:`stop_registered` of that token or of every
    child (until :func:`allow_starts`) raise :class:`Stopped` instead."""
    token = getattr(_local, "token", None)
    with _LIVE_LOCK:
        if _FLAGS.stopped(token):
            for key in ("stdout", "stderr"):     # the caller's log files, opened for this child
                if hasattr(kw.get(key), "close"):
                    kw[key].close()
            raise Stopped(f"not started after a stop: {os.path.basename(str(cmd[0]))}")
        p = subprocess.Popen(cmd, start_new_session=True, preexec_fn=_pdeathsig, **kw)
        p.seat_token = token
        _LIVE.add(p)
    _children().append(p)
    return p


def _session_groups(sids: set) -> set:
    """The process groups of the sessions ``sids`` (the sessions' own groups and those a member made with
    setpgid, e.g. ``timeout`` in tools/vcan_vm's host path), read from /proc."""
    groups = set(sids)
    try:
        names = [n for n in os.listdir("/proc") if n.isdigit()]
    except OSError:
        return groups
    for name in names:
        try:
            with open(f"/proc/{name}/stat", "rb") as f:
                stat = f.read()
            fields = stat[stat.rindex(b")") + 2:].split()   # state ppid pgrp session ...
            if int(fields[3]) in sids:
                groups.add(int(fields[2]))
        except (OSError, ValueError, IndexError):           # gone meanwhile
            continue
    return groups


def stop_registered(token=None) -> int:
    """Kill every process group of the session of every registered child of `token` (None: of every child), of
    every thread (SIGKILL: each child leads its own session), and start no new one of `token` (None: none at
    all) until :func:`allow_starts`; the runs they belong to raise :class:`Stopped`. Returns the number of
    registered children killed."""
    with _LIVE_LOCK:              # under the lock: no pid of the set is reaped (and reused) meanwhile
        _FLAGS.stop(token)
        hit = [p for p in _LIVE if _FLAGS.reaches(token, p.seat_token)]
        for p in hit:
            p.seat_stopped = True
        for group in _session_groups({p.pid for p in hit}) if hit else ():
            try:
                os.killpg(group, signal.SIGKILL)
            except ProcessLookupError:
                pass
        return len(hit)


def allow_starts(token=None) -> None:
    """Undo :func:`stop_registered` of `token` (None: the stop of every child; see :class:`StopFlags`)."""
    with _LIVE_LOCK:
        _FLAGS.allow(token)


def stopped_here() -> bool:
    """True when :func:`stop_registered` killed a child this thread started (since its last :func:`stop_all`)."""
    return any(getattr(p, "seat_stopped", False) for p in _children())


def _exited(p, timeout_s) -> bool:
    """Whether ``p`` has exited within `timeout_s` s (None: wait for it), without reaping it (its pid stays
    taken): a poll of a pidfd, else waitid(WNOWAIT)."""
    if p.returncode is not None:
        return True
    try:
        fd = os.pidfd_open(p.pid)
    except (AttributeError, OSError):             # no pidfd (old kernel): waitid without reaping, polled
        t_end = None if timeout_s is None else time.monotonic() + timeout_s
        while os.waitid(os.P_PID, p.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is None:
            if t_end is not None and time.monotonic() >= t_end:
                return False
            time.sleep(0.01)
        return True
    try:
        poller = select.poll()
        poller.register(fd, select.POLLIN)
        return bool(poller.poll(None if timeout_s is None else max(0, int(timeout_s * 1000))))
    finally:
        os.close(fd)


def _reap(p) -> int:
    """Take the exited ``p`` out of the registry, then reap it (its pid is freed only now): its exit status."""
    with _LIVE_LOCK:
        _LIVE.discard(p)
    return p.wait()


def wait(p, timeout=None) -> int:
    """``p.wait(timeout)`` for a child of :func:`start` (reaped only once out of the registry)."""
    if not _exited(p, timeout):
        raise subprocess.TimeoutExpired(p.args, timeout)
    return _reap(p)


def poll(p):
    """``p.poll()`` for a child of :func:`start`: its exit status, or None while it runs."""
    return _reap(p) if _exited(p, 0) else None


def stop(p, sig=signal.SIGTERM, grace=5.0):
    """Stop one of our children (its process group only), escalating to SIGKILL after `grace` s."""
    if poll(p) is not None:
        return p.returncode
    try:
        os.killpg(p.pid, sig)
    except ProcessLookupError:
        pass
    try:
        return wait(p, timeout=grace)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        return wait(p)


def stop_all():
    """Stop every child this thread started (its process group), the newest first."""
    kids = _children()
    for p in reversed(kids):
        stop(p)
    kids.clear()


def _on_signal(signum, frame):
    raise KeyboardInterrupt


def lcm_loopback_multicast():
    """As root, keep LCM multicast on loopback (idempotent): lo multicast on + 239.255.0.0/16 via lo.

    Returns a short note for the result line."""
    if os.geteuid() != 0 or shutil.which("ip") is None:
        return "not root: multicast route unchanged"
    link = subprocess.run(["ip", "link", "show", "lo"], capture_output=True, text=True).stdout
    if "MULTICAST" not in link:
        subprocess.run(["ip", "link", "set", "lo", "multicast", "on"], check=False)
    route = subprocess.run(["ip", "route", "show", "239.255.0.0/16"], capture_output=True, text=True).stdout
    if "dev lo" not in route:
        subprocess.run(["ip", "route", "replace", "239.255.0.0/16", "dev", "lo"], check=False)
    # The recorder's 64 MiB socket buffer (recv_buf_size in the URL) is capped by net.core.rmem_max.
    try:
        with open("/proc/sys/net/core/rmem_max") as f:
            if int(f.read()) < 67108864:
                with open("/proc/sys/net/core/rmem_max", "w") as g:
                    g.write("67108864\n")
                return "lo multicast route ok; rmem_max raised to 64 MiB"
    except (OSError, ValueError):
        return "lo multicast route ok; rmem_max unknown"
    return "lo multicast route ok"


def free_lcm_port(seed):
    """A UDP port no other LCM process has bound (LCM binds with SO_REUSEADDR; a plain bind then fails)."""
    base = 20000 + (os.getpid() * 7919 + int(time.time() * 1000) + seed) % 30000
    for i in range(2000):
        port = 20000 + (base + i * 131) % 30000
        with _ports_lock:                 # two runs of this process never get the same port
            if port in _ports_given:
                continue
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            try:
                s.bind(("0.0.0.0", port))
                _ports_given.add(port)
                return port
            except OSError:
                continue
            finally:
                s.close()
    raise RuntimeError("no free UDP port for LCM")


def find_build(arg):
    """The build tree of the binaries (seat_toolkit.experiment.paths.find_build); exits when there is none."""
    d = paths.find_build(arg)
    if d is None:
        where = arg or ", ".join(paths.BUILD_TREES)
        sys.exit(f"sil: no roller_plant + seat_ecu_sil under {where}/bin (build first: cmake --build --preset dev)")
    return str(d)
