"""tools/seat_bench stopped by a signal, and its output folder (a stand-in plant: no build).

The bench runs its plants through the sweep's runner: a stop signal kills the running plants (checked by their
pids), prints one line and exits 128 + the signal's number, and leaves the folder as it was: a new DIR (and the
parents the bench made for it) not created, an earlier bench's files untouched, no temporary folder beside DIR or
in $TMPDIR. The waits poll the stand-in's pid file (no sleeps sized to this machine's speed)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from seat_toolkit.seat_bench import cli

TOP = Path(__file__).resolve().parents[2]
#: every run notes its pid, writes its record and sleeps until killed
STAND_IN = """#!/bin/sh
echo $$ >> "$SEAT_TEST_PIDS"
out=""
while [ $# -gt 0 ]; do case "$1" in --out) out=$2;; esac; shift; done
: > "$out"; exec sleep 600
"""
WAIT_S = 120.0     # an upper bound only: each wait ends as soon as its condition holds


def _earlier_bench(d: Path) -> None:
    """An earlier bench's files in ``d`` (and one file of the user's)."""
    (d / "floors").mkdir(parents=True)
    for name in ("bench.csv", "bench.md", "index.html", "floors/field_floor.csv", "notes.txt"):
        (d / name).write_text(f"earlier {name}\n")


@pytest.mark.parametrize("earlier", [False, True], ids=["new_dir", "earlier_bench"])
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=lambda s: s.name)
def test_signal_leaves_the_folder_as_it_was(tmp_path, sig, earlier, alive, snapshot, signal_started):
    plant = tmp_path / "plant"
    plant.write_text(STAND_IN)
    os.chmod(plant, 0o755)
    (tmp_path / "tmp").mkdir()
    work = tmp_path / "work"
    work.mkdir()
    out = work / "bench" if earlier else work / "new" / "parent" / "bench"
    if earlier:
        _earlier_bench(out)
    before = snapshot(work)
    pids = tmp_path / "pids"
    env = {**os.environ, "TMPDIR": str(tmp_path / "tmp"), "SEAT_TEST_PIDS": str(pids), "SEAT_PLANT": str(plant)}
    proc = subprocess.Popen([sys.executable, "-m", "seat_toolkit.seat_bench.cli", "--quick", "--seats", "ps",
                             "--class", "EM6", "--workers", "2", "-o", str(out)], env=env, cwd=TOP,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, err = signal_started(proc, pids, sig, WAIT_S)
    assert proc.returncode == 128 + sig, (proc.returncode, err)
    assert err == f"seat_bench: interrupted by {sig.name}; nothing written\n", err
    started = [int(p) for p in pids.read_text().split()]
    t_end = time.monotonic() + WAIT_S
    while any(alive(p) for p in started):   # SIGKILLed by the runner; reaped by init once orphaned
        assert time.monotonic() < t_end, f"plants still running: {started}"
        time.sleep(0.05)
    assert snapshot(work) == before
    assert not list((tmp_path / "tmp").iterdir()), "temporary folders left behind"


def test_a_complete_bench_replaces_only_its_own_files(tmp_path, fake_plant, capsys, snapshot):
    out = tmp_path / "bench"
    _earlier_bench(out)
    rc = cli.main(["--quick", "--seats", "ps", "--class", "EM6", "-o", str(out)])
    assert rc == 0, capsys.readouterr().err
    assert (out / "notes.txt").read_text() == "earlier notes.txt\n"
    assert (out / "floors/field_floor.csv").read_text() == "earlier floors/field_floor.csv\n"   # not this bench's
    assert (out / "bench.csv").read_text().startswith("seat,controller,")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bench", "roller_plant"]    # nothing left beside DIR
    state = snapshot(out)
    for name in ("bench.csv", "bench.md", "index.html", "transmissibility.png", "seat_factor.png",
                 "floors/broadband_0.5-20Hz.csv"):
        assert state[name] not in ("dir", "fifo") and not state[name].startswith("link"), name


@pytest.mark.parametrize("what", ["link", "fifo", "folder"])
def test_an_output_name_that_is_not_a_regular_file_is_refused(tmp_path, fake_plant, capsys, snapshot, what):
    out = tmp_path / "bench"
    _earlier_bench(out)
    target = out / "bench.md"
    target.unlink()
    if what == "link":
        target.symlink_to(out / "notes.txt")
    elif what == "fifo":
        os.mkfifo(target)
    else:
        target.mkdir()
    before = snapshot(tmp_path)
    rc = cli.main(["--quick", "--seats", "ps", "--class", "EM6", "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.splitlines()) == 1 and "bench.md is a" in err, err
    assert snapshot(tmp_path) == before
