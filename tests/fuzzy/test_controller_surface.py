"""tools/controller_surface on a small grid: files written, CSV shape, accuracy within the issue's 0.5 N*s/m."""
from __future__ import annotations

import csv
import json
import os
import subprocess
from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[2]
EVALS = ([Path(os.environ["SEAT_FUZZY_EVAL"])] if os.environ.get("SEAT_FUZZY_EVAL") else []) + [
    TOP / "build" / p / "bin" / "seat_fuzzy_eval" for p in ("dev", "release", "asan")]
EVAL = next((p for p in EVALS if p.exists()), None)


def test_surface_small(tmp_path: Path):
    assert EVAL is not None, "seat_fuzzy_eval not built (run tools/test or build the dev preset)"
    out = tmp_path / "ctrl"
    p = subprocess.run([str(TOP / "tools" / "controller_surface"), "--grid", "21", "--random", "500",
                        "--out-dir", str(out), "--eval", str(EVAL)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    for name in ("surface.csv", "surface.png", "accuracy.json", "accuracy.md"):
        assert (out / name).stat().st_size > 0
    assert (out / "surface.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(out / "surface.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 21 * 21
    assert list(rows[0]) == ["e_m", "ec_mps", "c_semi_Nspm", "c_semi_ref_Nspm", "abs_err_Nspm"]
    assert all(200 - 1e-9 <= float(r["c_semi_Nspm"]) <= 1400 + 1e-9 for r in rows)
    acc = json.loads((out / "accuracy.json").read_text())
    assert acc["grid"]["n"] == 441 and acc["grid"]["max_abs_Nspm"] <= 0.5
    assert acc["random"]["n"] == 500 and acc["random"]["max_abs_Nspm"] <= 0.5
    # Z, Z -> S fully on: 200 N*s/m exactly, both firmware and reference
    centre = [r for r in rows if float(r["e_m"]) == 0.0 and float(r["ec_mps"]) == 0.0][0]
    assert float(centre["c_semi_Nspm"]) == 200.0 and abs(float(centre["c_semi_ref_Nspm"]) - 200.0) < 1e-6


@pytest.mark.parametrize("args,needle", [
    (["--grid", "1"], "--grid must be in 2..2001, got 1"),
    (["--random", "-1"], "--random must be in 0..10000000, got -1"),
    (["--grid", "x"], "argument --grid: invalid int value"),
    (["-o", "{file}"], "afile: is not a folder"),
    (["--out-dir", "{file}/sub"], "afile is not a folder"),
    (["-o", ""], "-o '': not a folder name"),
    (["--eval", "{tmp}/nope"], "nope: not an executable file"),
])
def test_bad_arguments_exit_2(tmp_path: Path, args, needle):
    """One line naming the option and its allowed range or problem, exit 2, nothing created or changed."""
    (tmp_path / "afile").write_text("user's file\n")
    argv = [a.format(file=tmp_path / "afile", tmp=tmp_path) for a in args]
    if "-o" not in args and "--out-dir" not in args:
        argv += ["-o", str(tmp_path / "out")]
    p = subprocess.run([str(TOP / "tools" / "controller_surface"), *argv], capture_output=True,
                       text=True, timeout=60)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and needle in lines[0], (p.returncode, p.stderr)
    assert lines[0].startswith("tools/controller_surface: ") and p.stdout == ""
    assert sorted(x.name for x in tmp_path.iterdir()) == ["afile"]
    assert (tmp_path / "afile").read_text() == "user's file\n"


@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder"])
def test_output_not_a_regular_file_exit_2(tmp_path: Path, kind):
    """An output name that is a link, a FIFO or a folder: one line naming it, exit 2, before any run; nothing
    replaced or written (before: the link itself was replaced, a folder raised a traceback after the runs)."""
    out = tmp_path / "ctrl"
    out.mkdir()
    (tmp_path / "keep.csv").write_text("user's file\n")
    what = {"symlink": "is a symbolic link", "fifo": "is a FIFO, device or socket", "folder": "is a folder"}[kind]
    if kind == "symlink":
        os.symlink(tmp_path / "keep.csv", out / "surface.csv")
    elif kind == "fifo":
        os.mkfifo(out / "accuracy.json")
    else:
        (out / "accuracy.md").mkdir()
    before = sorted(p.name for p in out.iterdir())
    p = subprocess.run([str(TOP / "tools" / "controller_surface"), "--grid", "2", "--random", "0", "-o", str(out)],
                       capture_output=True, text=True, timeout=60)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and what in lines[0] and "not replaced" in lines[0], p.stderr
    assert sorted(x.name for x in out.iterdir()) == before and p.stdout == ""
    assert (tmp_path / "keep.csv").read_text() == "user's file\n"
    assert kind != "symlink" or (out / "surface.csv").is_symlink()
