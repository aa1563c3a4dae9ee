"""The bench reads a run's record through the toolkit's plant-record reader (``seat_toolkit.logs``): the stand-in
plant writes the record the plant writes (the columns of ``plant_sim/plant_record.toml``, read here with tomllib,
and those of the real ``roller_plant --floor`` record when it is built); a record lacking a column or cut short
is one line naming the file (a failed run in the bench; exit 2 as a ``--floor`` log, nothing written)."""
import json
import os
import subprocess
import tomllib

import numpy as np
import pytest

from seat_toolkit import logs
from seat_toolkit.experiment import paths
from seat_toolkit.seat_bench import cli, floor_log
from seat_toolkit.seat_bench.plant import RECORD_COLUMNS, Candidate, PlantRunError, read_record, run_plant

RECORD_TOML = paths.ROOT / "plant_sim" / "plant_record.toml"


def toml_columns():
    """The record's columns in order, from the one source the generated modules are written from."""
    return tuple(c["name"] for c in tomllib.loads(RECORD_TOML.read_text())["column"])


def stand_in_record(plant, tmp_path, seat="sas", name="rec.npy", env=None):
    out = tmp_path / name
    subprocess.run([str(plant), "--seat", seat, "--floor", "sine:2.0:1.0", "--duration", "2", "--driver-mass",
                    "75", "--out", str(out)], check=True, env={**os.environ, **(env or {})})
    return out


def test_the_stand_in_writes_every_column_of_the_plants_record(tmp_path, fake_plant):
    arr = np.load(stand_in_record(fake_plant, tmp_path))
    assert arr.dtype.names == toml_columns()
    assert all(arr.dtype[n] == np.dtype("<f8") for n in arr.dtype.names)
    assert arr.size == 2001 and np.all(arr["drum_contact_force_N"] == 0.0)


def test_the_stand_in_writes_the_real_plants_layout(tmp_path, fake_plant):
    real_plant = paths.build_dir() / "bin" / "roller_plant"
    if not real_plant.exists():
        pytest.skip(f"{real_plant} not built")
    real = np.load(stand_in_record(real_plant, tmp_path, name="real.npy"))
    fake = np.load(stand_in_record(fake_plant, tmp_path, name="fake.npy"))
    assert fake.dtype == real.dtype and fake.size == real.size


def test_read_record_returns_the_bench_columns_and_the_side_file(tmp_path, fake_plant):
    rec = stand_in_record(fake_plant, tmp_path)
    cols, meta = read_record(rec)
    ref = np.load(rec)
    assert tuple(cols) == RECORD_COLUMNS
    for k in RECORD_COLUMNS:
        assert cols[k].dtype == np.float64 and cols[k].flags["C_CONTIGUOUS"]
        assert np.array_equal(cols[k], ref[k])
    assert meta == json.loads((tmp_path / "rec.npy.meta.json").read_text())


def without(rec, column):
    arr = np.load(rec)
    keep = [n for n in arr.dtype.names if n != column]
    np.save(rec, np.array(arr[keep].tolist(), dtype=[(n, "<f8") for n in keep]))
    return rec


def truncated(rec):
    data = rec.read_bytes()
    rec.write_bytes(data[:len(data) // 2])
    return rec


@pytest.mark.parametrize("column", ["seat_defl_m", "road_right_m"])
def test_a_record_lacking_a_column_is_one_line_naming_the_file_and_the_column(tmp_path, fake_plant, column):
    rec = without(stand_in_record(fake_plant, tmp_path), column)
    with pytest.raises(logs.LogError) as e:
        read_record(rec)
    assert "\n" not in str(e.value) and str(e.value).startswith(f"{rec}: ") and column in str(e.value)


def test_a_truncated_record_is_one_line_naming_the_file(tmp_path, fake_plant):
    rec = truncated(stand_in_record(fake_plant, tmp_path))
    with pytest.raises(logs.LogError) as e:
        read_record(rec)
    assert "\n" not in str(e.value) and str(e.value).startswith(f"{rec}: ") and ".npy" in str(e.value)


def test_a_run_whose_record_lacks_a_column_fails_naming_it(tmp_path, fake_plant, monkeypatch):
    monkeypatch.setenv("FAKE_PLANT_DROP", "seat_defl_m")
    with pytest.raises(PlantRunError, match="missing field.*seat_defl_m"):
        run_plant(Candidate("ps", "passive", "passive", None, str(fake_plant)), "sine:2.0:1.0", 75.0, 1, 2.0)


def with_nan(rec, column, row):
    arr = np.load(rec)
    arr[column][row] = np.nan
    np.save(rec, arr)
    return rec


BAD_FLOORS = {"lacking cab_floor_acc_mps2": (lambda r: without(r, "cab_floor_acc_mps2"), "cab_floor_acc_mps2"),
              "lacking road_left_m": (lambda r: without(r, "road_left_m"), "road_left_m"),
              "truncated": (truncated, ".npy"),
              "nan floor": (lambda r: with_nan(r, "cab_floor_acc_mps2", 700), "row 700")}


@pytest.mark.parametrize("bad", list(BAD_FLOORS))
def test_a_bad_record_as_floor_log_is_one_line_exit_2_nothing_written(tmp_path, fake_plant, capsys, bad):
    spoil, words = BAD_FLOORS[bad]
    rec = spoil(stand_in_record(fake_plant, tmp_path, seat="ps"))
    out = tmp_path / "out"
    rc = cli.main(["--floor", str(rec), "--seats", "ps", "--quick", "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and str(rec) in err and words in err, err
    assert not out.exists()


def test_a_floor_file_npy_is_read_by_its_floor_field(tmp_path):
    """A floor file as a structured array (``t_s, floor_acc_mps2``: what the plant reads, not a record)."""
    t = np.arange(12001) / 1000.0
    arr = np.zeros(t.size, dtype=[("t_s", "<f8"), ("floor_acc_mps2", "<f8")])
    arr["t_s"], arr["floor_acc_mps2"] = t, np.sin(2 * np.pi * 3.0 * t)
    np.save(tmp_path / "floor.npy", arr)
    t1, x1, fs = floor_log.read_floor_log(tmp_path / "floor.npy")
    assert np.array_equal(t1, t) and np.array_equal(x1, arr["floor_acc_mps2"]) and fs == pytest.approx(1000.0)
