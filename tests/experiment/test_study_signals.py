"""tools/optimize, plant_sim/run_sensitivity and the experiment stopped by a signal (a stand-in plant: no build).

They run their plants through the sweep's runner; a stop signal (here SIGTERM and SIGINT) kills the running
plants (checked by their pids), removes the runs' temporary folders, prints one line without a traceback and exits
128 + the signal's number. The waits poll the stand-in's pid file (no sleeps sized to this machine's speed)."""
from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[2]
#: every run writes its record and sleeps until killed; --help answers (run_sensitivity asks it first)
STAND_IN = """#!/bin/sh
case " $* " in *" --help "*) echo "roller_plant stand-in"; exit 0;; esac
echo $$ >> "$SEAT_TEST_PIDS"
out=""
while [ $# -gt 0 ]; do case "$1" in --out) out=$2;; esac; shift; done
: > "$out"; exec sleep 600
"""
WAIT_S = 120.0     # an upper bound only: each wait ends as soon as its condition holds


def _sensitivity(d: Path, plant: Path) -> list:
    return [str(TOP / "plant_sim" / "run_sensitivity"), "--quick", "--only", "^paper$", "-o", str(d / "sens"),
            "--plant", str(plant), "--workers", "2"]


def _optimize(d: Path, plant: Path) -> list:
    spec = TOP / "analysis/src/seat_toolkit/experiment/specs/optimize_example.toml"
    return [str(TOP / "tools" / "optimize"), str(spec), "-o", str(d / "opt"), "--plant", str(plant),
            "--workers", "2", "--no-progress"]


@pytest.mark.parametrize("tool", [_sensitivity, _optimize], ids=["run_sensitivity", "optimize"])
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=lambda s: s.name)
def test_signal_stops_cleanly(tmp_path, tool, sig, alive, signal_started):
    plant = tmp_path / "plant"
    plant.write_text(STAND_IN)
    os.chmod(plant, 0o755)
    (tmp_path / "tmp").mkdir()
    env = {**os.environ, "TMPDIR": str(tmp_path / "tmp"), "SEAT_TEST_PIDS": str(tmp_path / "pids")}
    proc = subprocess.Popen(tool(tmp_path, plant), env=env, cwd=TOP, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    pids = tmp_path / "pids"
    out, err = signal_started(proc, pids, sig, WAIT_S)
    assert proc.returncode == 128 + sig, (proc.returncode, out, err)
    assert "Traceback" not in err, err
    assert f"stopped by {sig.name}" in err.splitlines()[-1], err
    started = [int(p) for p in pids.read_text().split()]
    t_end = time.monotonic() + WAIT_S
    while any(alive(p) for p in started):   # SIGKILLed by the runner; reaped by init once orphaned
        assert time.monotonic() < t_end, f"plants still running: {started}"
        time.sleep(0.05)
    assert not list((tmp_path / "tmp").iterdir()), "temporary folders left behind"
