"""A stop of tools/sweep also stops its running SIL runs (transport = "sil-lcm": ECU, plant and recorder processes
started by seat_toolkit.sil in the sweep's thread; runner.stop_children reaches them through the SIL's registry).

A sweep of one 600 s SIL run gets SIGTERM once psutil sees the run's ECU and plant processes (an event, not a
sleep): it exits 143 with its one line (the run not journalled: neither a pass nor a failed row), and no ECU, plant
or recorder process is left (the sweep's former descendants, and any process whose command line names the test's
folder), no temporary file either. The same command then runs the run again (its ECU and plant appear again) and a
second SIGTERM stops it as cleanly. Before, the stop waited for the SIL run's end (600 simulated s)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import contextlib
import os
import signal
import subprocess
import time

import psutil
from exp_common import BUILD, PLANT, ROOT

WAIT_S = 120.0    # an upper bound only: each wait ends as soon as its condition holds
SIL_BINS = ("roller_plant", "seat_ecu_sil", "seat_sil_lcm_rec", "lcm-logger")
SPEC = '[fixed]\nseat = "sas"\nduration = 600\nseed = 3\ntransport = "sil-lcm"\n'


def _sil_procs(procs) -> dict:
    """{binary name: [processes]} of the SIL's live processes among `procs` (by the basename of argv[0])."""
    found = {}
    for q in procs:
        with contextlib.suppress(psutil.Error):
            if q.status() == psutil.STATUS_ZOMBIE:
                continue
            cmd = q.cmdline()
            name = os.path.basename(cmd[0]) if cmd else ""
            if name in SIL_BINS:
                found.setdefault(name, []).append(q)
    return found


def _under(d: Path) -> list:
    """Every live process (not a zombie) whose command line names a path under `d` (orphans included)."""
    out = []
    for q in psutil.process_iter():
        with contextlib.suppress(psutil.Error):
            if q.status() != psutil.STATUS_ZOMBIE and any(str(d) in arg for arg in q.cmdline()):
                out.append(q)
    return out


def _sweep_until_sil_runs(d: Path):
    """tools/sweep of SPEC into d/out, returned once its SIL run's ECU and roller_plant (the bus controller one)
    run; with the run's processes (the sweep's descendants then)."""
    env = {**os.environ, "TMPDIR": str(d / "tmp"), "SEAT_PLANT": PLANT, "SEAT_BUILD_DIR": BUILD}
    proc = subprocess.Popen([str(ROOT / "tools" / "sweep"), str(d / "s.toml"), "-o", str(d / "out"), "--plant", PLANT,
                             "--workers", "1", "--no-progress"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    t_end = time.monotonic() + WAIT_S
    while True:
        assert proc.poll() is None and time.monotonic() < t_end, proc.communicate()
        kids = psutil.Process(proc.pid).children(recursive=True)
        found = _sil_procs(kids)
        plants = [q for q in found.get("roller_plant", []) if "--controller" in q.cmdline()]
        if found.get("seat_ecu_sil") and plants:
            return proc, kids
        time.sleep(0.05)


def _stop_and_check(d: Path, proc, kids: list) -> None:
    """SIGTERM the sweep: exit 143, its one line, nothing journalled, no SIL process or temporary file left."""
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=WAIT_S)
    assert proc.returncode == 143, (proc.returncode, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tools/sweep: stopped by SIGTERM"), err
    journal = d / "out" / "runs.jsonl"
    assert not journal.exists() or journal.read_text() == "", journal.read_text()   # neither ok nor failed
    gone, alive = psutil.wait_procs(kids, timeout=0)    # the sweep has exited: they must be gone already
    assert not _sil_procs(alive), f"SIL processes left: {alive}"
    assert not _under(d), f"processes left under {d}: {_under(d)}"
    assert not list((d / "tmp").iterdir()), "temporary files left behind"


def test_sigterm_stops_a_running_sil_run_and_the_resume_runs_it_again(tmp_path):
    (tmp_path / "s.toml").write_text(SPEC)
    (tmp_path / "tmp").mkdir()
    proc = None
    try:
        proc, kids = _sweep_until_sil_runs(tmp_path)
        _stop_and_check(tmp_path, proc, kids)
        proc, kids = _sweep_until_sil_runs(tmp_path)      # the resume: the stopped run runs again
        _stop_and_check(tmp_path, proc, kids)
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.communicate()
        for q in _under(tmp_path):
            with contextlib.suppress(psutil.Error):
                q.kill()
