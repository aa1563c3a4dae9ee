"""A measured floor log as the plant's floor file: the same floor as a 512 Hz CSV and as a 1 kHz ASAM MDF4
(written by asammdf) gives the same SEAT on the same (stand-in) seat; bad logs are refused in one line with
exit 2 and nothing written."""
import math

import numpy as np
import pytest

from seat_toolkit import logs
from seat_toolkit.seat_bench import cli, floor_log, signals
from seat_toolkit.seat_bench.plant import Candidate, run_plant

FREQS_HZ = np.array([0.7, 1.1, 1.6, 2.3, 3.1, 4.4, 6.2, 8.8, 12.5, 17.0])


def multisine(t):
    """An analytic floor, m/s^2: ten sines 0.7-17 Hz with fixed phases (the same signal at any rate)."""
    ph = np.linspace(0.3, 5.9, FREQS_HZ.size)
    return sum(0.4 * np.sin(2 * math.pi * f * t + p) for f, p in zip(FREQS_HZ, ph))


def write_csv(path, fs_hz, duration_s=40.0, header="time,acc_floor", rows=None):
    t = np.arange(int(duration_s * fs_hz)) / fs_hz
    data = rows if rows is not None else np.column_stack([t, multisine(t)])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.17g")
    return path


def write_mf4(path, fs_hz=1000.0, duration_s=40.0):
    from asammdf import MDF, Signal

    t = np.arange(int(duration_s * fs_hz)) / fs_hz
    mdf = MDF(version="4.10")
    mdf.append([Signal(multisine(t), t, name="floor_z", unit="m/s^2")])
    mdf.save(str(path), overwrite=True)
    mdf.close()
    return path


def seat_of(floor_file):
    c = Candidate("ps", "passive", "passive", None, __import__("os").environ["SEAT_PLANT"])
    cols, _ = run_plant(c, str(floor_file), 75.0, 1, None)
    return signals.seat_values(cols["seat_acc_mps2"], cols["cab_floor_acc_mps2"], 1000.0, skip_s=2.0)


def test_csv_512hz_and_mdf4_1khz_give_the_same_seat(tmp_path, fake_plant):
    info_csv = floor_log.prepare_floor_log(write_csv(tmp_path / "f512.csv", 512.0), tmp_path / "a.csv",
                                           time_col="time", floor_col="acc_floor")
    info_mdf = floor_log.prepare_floor_log(write_mf4(tmp_path / "f1k.mf4"), tmp_path / "b.csv", floor_col="floor_z")
    assert info_csv["fs_in_hz"] == pytest.approx(512.0) and info_mdf["fs_in_hz"] == pytest.approx(1000.0)
    aw_f1, aw_s1, sf1 = seat_of(tmp_path / "a.csv")
    aw_f2, aw_s2, sf2 = seat_of(tmp_path / "b.csv")
    # the analytic floor's Wk a_w: sum of the sines' weighted powers (ISO 2631-1 Table 3 factors would do too)
    assert aw_f1 == pytest.approx(aw_f2, rel=2e-3)
    # tolerance: the 512 Hz log resampled by the Kaiser(5) FIR (pass-band ripple < 0.2 % below 200 Hz, see
    # test_signals) and the files' different last sample (40 s at 512 Hz ends 1.95 ms earlier): 0.2 % allowed,
    # 0.03 % measured (also on the real plant, ps and sas)
    assert sf1 == pytest.approx(sf2, rel=2e-3)


def run_cli(argv, capsys):
    rc = cli.main(argv)
    err = capsys.readouterr().err
    return rc, err


def bad_logs(tmp_path):
    t = np.arange(0, 20.0, 0.001)
    nan_rows = np.column_stack([t, np.sin(t)])
    nan_rows[5000, 1] = np.nan
    gap_t = np.concatenate([t[:5000], t[5100:]])
    return {
        "short": (write_csv(tmp_path / "short.csv", 1000.0, duration_s=5.0), ["--time-col", "time", "--floor-col",
                  "acc_floor"], "at least 10 s"),
        "slow": (write_csv(tmp_path / "slow.csv", 100.0), ["--time-col", "time", "--floor-col", "acc_floor"], "160"),
        "missing": (write_csv(tmp_path / "m.csv", 1000.0), ["--time-col", "time", "--floor-col", "nope"], "nope"),
        "no floor column": (write_csv(tmp_path / "n.csv", 1000.0), ["--time-col", "time"], "--floor-col"),
        "ambiguous": (write_csv(tmp_path / "amb.csv", 1000.0, header="t_s,floor_acc_mps2,cab_floor_acc_mps2",
                                rows=np.column_stack([t, np.sin(t), np.sin(t)])), [], "ambiguous"),
        "duplicate": (write_csv(tmp_path / "dup.csv", 1000.0, header="t_s,acc,acc",
                                rows=np.column_stack([t, np.sin(t), np.sin(t)])), ["--floor-col", "acc"], "acc"),
        "nan": (write_csv(tmp_path / "nan.csv", 1000.0, rows=nan_rows), ["--time-col", "time", "--floor-col",
                "acc_floor"], ""),
        "gap": (write_csv(tmp_path / "gap.csv", 1000.0, rows=np.column_stack([gap_t, np.sin(gap_t)])),
                ["--time-col", "time", "--floor-col", "acc_floor"], ""),
    }


@pytest.mark.parametrize("case", ["short", "slow", "missing", "no floor column", "ambiguous", "duplicate", "nan",
                                  "gap"])
def test_a_bad_log_is_one_line_exit_2_nothing_written(case, tmp_path, fake_plant, capsys):
    path, opts, words = bad_logs(tmp_path)[case]
    out = tmp_path / "out"
    rc, err = run_cli(["--floor", str(path), *opts, "-o", str(out)], capsys)
    assert rc == 2, err
    assert err.count("\n") == 1 and str(path) in err and words in err, err
    assert not out.exists()


@pytest.mark.parametrize("argv,words", [(["--class", "EM10"], "EM1, EM2"), (["--class", "em6"], "allowed"),
                                        (["--time-col", "t"], "--floor LOG"), (["--duration", "0.1"], "1 to 3600"),
                                        (["--stroke-mm", "0"], "1 to 500 mm"), (["--workers", "0"], "1 to 64"),
                                        (["--specs", "nope.fcl"], "nope.fcl")])
def test_bad_options_are_one_line_exit_2_nothing_written(argv, words, tmp_path, fake_plant, capsys):
    out = tmp_path / "out"
    rc, err = run_cli([*argv, "-o", str(out)], capsys)
    assert rc == 2 and err.count("\n") == 1 and words in err, err
    assert not out.exists()


def test_a_plant_record_npy_is_read_by_its_floor_field(tmp_path):
    t = np.arange(12000) / 1000.0
    rec = np.zeros(t.size, dtype=[(n, "<f8") for n in logs.PLANT_COLUMNS])    # the record the plant writes
    rec["t_s"], rec["cab_floor_acc_mps2"], rec["seat_acc_mps2"] = t, multisine(t), 0.5 * multisine(t)
    np.save(tmp_path / "rec.npy", rec)
    t1, x1, fs = floor_log.read_floor_log(tmp_path / "rec.npy")
    assert fs == pytest.approx(1000.0) and np.array_equal(x1, multisine(t))
    _, x2, _ = floor_log.read_floor_log(tmp_path / "rec.npy", floor_col="seat_acc_mps2")
    assert np.array_equal(x2, 0.5 * multisine(t))
    with pytest.raises(floor_log.BenchError, match="--time-col applies to CSV"):
        floor_log.read_floor_log(tmp_path / "rec.npy", time_col="t_s")


def test_a_dc_coupled_floor_log_drives_the_seat_with_its_vibration_only(tmp_path):
    """A floor accelerometer that logs 1 g plus an offset: the floor file is the vibration alone (the log's mean
    removed and reported), equal to the file of the same log without the offset; driven into the seat as floor
    acceleration the 1 g would act as a change of gravity."""
    t = np.arange(int(40.0 * 512)) / 512.0
    plain = write_csv(tmp_path / "ac.csv", 512.0)
    dc = write_csv(tmp_path / "dc.csv", 512.0, rows=np.column_stack([t, multisine(t) + 9.80665 + 0.21]))
    i_ac = floor_log.prepare_floor_log(plain, tmp_path / "a.csv", time_col="time", floor_col="acc_floor")
    i_dc = floor_log.prepare_floor_log(dc, tmp_path / "b.csv", time_col="time", floor_col="acc_floor")
    # the multisine's own mean over 40 s is small but not zero; the offset is what the two means differ by
    assert i_dc["mean_removed_mps2"] - i_ac["mean_removed_mps2"] == pytest.approx(10.01665, rel=1e-9)
    a = np.loadtxt(tmp_path / "a.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(tmp_path / "b.csv", delimiter=",", skiprows=1)
    assert np.array_equal(a[:, 0], b[:, 0])
    assert np.max(np.abs(a[:, 1] - b[:, 1])) < 1e-9
    assert abs(float(np.mean(b[:, 1]))) < 1e-3
