"""tools/seat_bench end to end on the stand-in plant (a linear 1-DOF seat, :mod:`fake_plant`): bench.csv has
exactly the columns of the issue; the damping test finds the analytic 1-DOF resonance and transmissibility
|T| = |(k + icω)/(k − mω² + icω)|; the outputs are written."""
import csv
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from seat_toolkit.seat_bench import cli, limits
from seat_toolkit.seat_bench.bench import COLUMNS

_spec = importlib.util.spec_from_file_location("fake_plant_model", Path(__file__).with_name("fake_plant.py"))
FAKE = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(FAKE)

ISSUE_COLUMNS = ("seat, controller, spec, spec_hash, test_mass_kg, input, seed, duration_s, floor_a_w_mps2, "
                 "seat_a_w_mps2, seat_factor, resonance_hz, damping_transmissibility, end_stop_impacts, "
                 "end_stop_peak_force_N, max_travel_m").split(", ")


def t_abs(f_hz, m_kg):
    w = 2 * math.pi * f_hz
    k, c = FAKE.K_NPM, FAKE.C_NSPM
    return abs((k + 1j * c * w) / (k - m_kg * w * w + 1j * c * w))


def test_columns_are_the_issues():
    assert COLUMNS == ISSUE_COLUMNS


def test_quick_bench_on_a_linear_seat(tmp_path, fake_plant, capsys):
    out = tmp_path / "bench"
    rc = cli.main(["--quick", "--seats", "ps", "--class", "EM6", "-o", str(out)])
    assert rc == 0, capsys.readouterr().err
    with open(out / "bench.csv") as f:
        rd = csv.DictReader(f)
        assert rd.fieldnames == ISSUE_COLUMNS
        rows = list(rd)
    seat_rows = [r for r in rows if r["input"] == "iso7096:EM6"]
    assert sorted(float(r["test_mass_kg"]) for r in seat_rows) == [limits.mass_kg("light"), limits.mass_kg("heavy")]
    for r in seat_rows:
        assert float(r["seat_factor"]) == pytest.approx(float(r["seat_a_w_mps2"]) / float(r["floor_a_w_mps2"]))
    (damp,) = [r for r in rows if r["input"].startswith("damping:")]
    m = limits.mass_kg("inert")
    assert float(damp["test_mass_kg"]) == m
    f_grid = np.linspace(0.5, 4.0, 3501)
    f_peak = f_grid[np.argmax([t_abs(f, m) for f in f_grid])]
    f_res = float(damp["resonance_hz"])
    assert abs(f_res - f_peak) <= 0.125 + 1e-9          # the quick grid: 0.5 Hz step refined to 0.125 Hz
    assert float(damp["damping_transmissibility"]) == pytest.approx(t_abs(f_res, m), rel=5e-3)
    # 40 % of the 80 mm stroke peak to peak: the floor's peak acceleration (2πf)² 16 mm, its r.m.s. /√2, weighted
    a_peak = (2 * math.pi * f_res) ** 2 * 0.016
    assert 0.3 * a_peak / math.sqrt(2) < float(damp["floor_a_w_mps2"]) < 1.1 * a_peak / math.sqrt(2)
    assert damp["seat_factor"] == ""
    for name in ("bench.md", "index.html", "transmissibility.png", "seat_factor.png", "floors/broadband_0.5-20Hz.csv"):
        assert (out / name).is_file(), name
    md = (out / "bench.md").read_text()
    assert "no verdict (no public limit)" in md and "not public" in md


@pytest.mark.parametrize("name", ["bench.csv", "seat_factor.png", "floors/field_floor.csv"])
@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder"])
def test_output_file_in_the_way_exit_2(tmp_path, fake_plant, capsys, snapshot, name, kind):
    """An output file of the bench that is a link, FIFO or folder: one line naming it, exit 2, before any run
    and before the floor log is read; nothing replaced (before: the figures were written through a link, a
    folder ended in a traceback after the whole bench)."""
    import os

    out = tmp_path / "bench"
    (out / "floors").mkdir(parents=True)
    (tmp_path / "keep.txt").write_text("user's file\n")
    log = tmp_path / "floor.csv"
    log.write_text("t,acc\n" + "".join(f"{k / 1000.0!r},0.0\n" for k in range(12000)))
    p = out / name
    {"symlink": lambda: os.symlink(tmp_path / "keep.txt", p), "fifo": lambda: os.mkfifo(p), "folder": p.mkdir}[kind]()
    before = snapshot(tmp_path)
    rc = cli.main(["--quick", "--seats", "ps", "--floor", str(log), "--time-col", "t", "--floor-col", "acc",
                   "-o", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith(f"seat_bench: -o {out}: {name} is "), err
    assert err[0].endswith("not a regular file: not replaced")
    assert snapshot(tmp_path) == before
