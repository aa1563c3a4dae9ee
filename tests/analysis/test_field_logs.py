"""Field logs: the same seat signal as a 512 Hz data-logger CSV, a 1 kHz ASAM MDF4 file (written with asammdf)
and a plant CSV gives the same a_w within 1 %, and each result names the column/channel it used.

Reference: a sum of sines at 2, 5 and 12.5 Hz has a_w = sqrt(sum (A_i W_k(f_i))^2 / 2), with W_k(f_i) from
ISO 2631-1 Table 3 (2 % tolerance: the table is rounded and given at nominal frequencies).
"""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from seat_toolkit import cli, logs
from seat_toolkit.analysis import summary

# ISO 2631-1:1997 Table 3, Wk x 1000 at the nominal band centres used here
WK_TABLE = {2.0: 531, 5.0: 1039, 12.5: 902}
AMPS_MPS2 = {2.0: 1.0, 5.0: 0.7, 12.5: 0.5}
DURATION_S = 60.0


def seat_signal(t):
    """Seat acceleration in m/s^2: the sum of sines of AMPS_MPS2."""
    return sum(a * np.sin(2 * np.pi * f * t + 0.3 * f) for f, a in AMPS_MPS2.items())


def floor_signal(t):
    """Cab-floor acceleration in m/s^2 (1.25 x the seat, phase-shifted)."""
    return 1.25 * sum(a * np.sin(2 * np.pi * f * t + 0.3 * f + 0.2) for f, a in AMPS_MPS2.items())


A_W_TABLE = math.sqrt(sum((a * WK_TABLE[f] / 1000.0) ** 2 / 2 for f, a in AMPS_MPS2.items()))


@pytest.fixture
def three_logs(tmp_path, write_csv):
    import asammdf

    t1k = np.arange(int(DURATION_S * 1000)) / 1000.0
    plant = write_csv(tmp_path / "plant.csv", t1k, seat_signal(t1k), floor_signal(t1k))
    t512 = np.arange(int(DURATION_S * 512)) / 512.0
    field = tmp_path / "logger.csv"
    with open(field, "w") as fh:
        fh.write("time,accZ,accFloorZ,temp_C\n")
        np.savetxt(fh, np.column_stack([t512, seat_signal(t512), floor_signal(t512), 20 + 0 * t512]),
                   fmt="%.9g", delimiter=",")
    mdf_path = tmp_path / "logger.mf4"
    with asammdf.MDF(version="4.10") as mdf:
        mdf.append([asammdf.Signal(seat_signal(t1k), t1k, name="accZ", unit="m/s^2"),
                    asammdf.Signal(floor_signal(t1k), t1k, name="accFloorZ", unit="m/s^2")])
        mdf.save(mdf_path, overwrite=True)
    return plant, field, mdf_path


def test_same_a_w_from_csv_mdf_and_plant(three_logs):
    plant, field, mdf_path = three_logs
    sp = summary.summarize(plant)
    sf = summary.summarize(field, time_col="time", acc_col="accZ", floor_col="accFloorZ")
    sm = summary.summarize(mdf_path, acc_col="accZ", floor_col="accFloorZ")
    assert sp.a_w_mps2 == pytest.approx(A_W_TABLE, rel=0.02)
    for s in (sf, sm):
        assert s.a_w_mps2 == pytest.approx(sp.a_w_mps2, rel=0.01), s.source
        assert s.seat_factor == pytest.approx(sp.seat_factor, rel=0.01)
        assert s.vdv_mps175 == pytest.approx(sp.vdv_mps175, rel=0.01)
    assert sf.fs_hz == pytest.approx(512.0) and sf.n_samples == int(DURATION_S * 512)
    assert any("resampled 512 Hz x 2 = 1024 Hz" in n for n in sf.notes)
    assert sf.duration_s == pytest.approx(DURATION_S) and sm.duration_s == pytest.approx(DURATION_S)
    assert sm.fs_hz == pytest.approx(1000.0)
    assert sp.seat_factor == pytest.approx(0.8, rel=1e-3)
    # which channel was used
    assert "'accZ'" in sf.source and "'time'" in sf.source and "'accFloorZ'" in sf.source
    assert sm.source.startswith("MDF") and "'accZ'" in sm.source
    assert sp.source.startswith("plant CSV")


def test_cli_names_the_channel(three_logs, capsys):
    _, field, mdf_path = three_logs
    assert cli.main(["summary", str(field), "--time-col", "time", "--acc-col", "accZ"]) == 0
    out = capsys.readouterr().out
    assert "source" in out and "'accZ'" in out and "no floor channel" in out
    assert cli.main(["summary", "--json", str(mdf_path), "--acc-col", "accZ"]) == 0
    d = json.loads(capsys.readouterr().out)[0]
    assert "'accZ'" in d["source"] and "'accFloorZ'" not in d["source"] and d["seat_factor"] is None


def test_mdf_default_channels(tmp_path):
    import asammdf

    t = np.arange(5000) / 1000.0
    p = tmp_path / "plantlike.mf4"
    with asammdf.MDF(version="4.10") as mdf:
        mdf.append([asammdf.Signal(seat_signal(t), t, name="seat_acc_mps2"),
                    asammdf.Signal(floor_signal(t), t, name="cab_floor_acc_mps2")])
        mdf.save(p, overwrite=True)
    log = logs.read_mdf(p)
    assert log.meta["channels"] == {"time": "master of seat_acc_mps2", "seat_acc_mps2": "seat_acc_mps2",
                                    "cab_floor_acc_mps2": "cab_floor_acc_mps2"}
    assert log.fs_hz == pytest.approx(1000.0) and log["seat_acc_mps2"].size == 5000


def test_low_rate_refused(tmp_path):
    p = tmp_path / "slow.csv"
    t = np.arange(1500) / 150.0
    p.write_text("time,accZ\n" + "".join(f"{a:.6f},{b:.6f}\n" for a, b in zip(t, seat_signal(t))))
    with pytest.raises(logs.LogError, match=r"sample rate 150 Hz too low \(allowed >= 160 Hz"):
        summary.summarize(p, time_col="time", acc_col="accZ")


def test_fresh_venv_non_editable_install_reads_csv_lcm_candump(tmp_path, write_csv):
    """`pip install` of a copy of analysis/ (symlinks dereferenced, no repository beside it) into a fresh
    venv; the installed package reads a CSV, the LCM excerpt and the candump excerpt with its package data."""
    import shutil
    import sysconfig
    from pathlib import Path

    repo = Path(__file__).resolve().parents[2]
    src = tmp_path / "src" / "analysis"
    shutil.copytree(repo / "analysis", src, symlinks=False,
                    ignore=shutil.ignore_patterns("*.egg-info", "build", "__pycache__"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    purelib = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()
    # the pinned dependencies come from the project venv (offline); the package itself is installed fresh
    Path(purelib, "project_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check", "--no-deps",
                        "--no-build-isolation", str(src)], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    shutil.rmtree(tmp_path / "src")                      # nothing of the source tree is needed any more
    t = np.arange(3000) / 1000.0
    csv_path = write_csv(tmp_path / "run.csv", t, seat_signal(t))
    data = repo / "tests" / "analysis" / "data"
    code = (
        "import sys, seat_toolkit as r\n"
        "from seat_toolkit import logs\nfrom seat_toolkit.analysis import summary\n"
        f"assert r.__file__.startswith({purelib!r}), r.__file__\n"
        "assert '_protocol' in str(logs.DEFAULT_DBC) and logs.DEFAULT_DBC.is_file()\n"
        "from importlib import metadata\n"
        "md = metadata.metadata('seat-toolkit')\n"
        "assert md['Version'] == r.__version__ and md['License'] == 'Apache-2.0' and md['Author'], dict(md)\n"
        f"s = summary.summarize({str(csv_path)!r}); print('csv', repr(s.a_w_mps2))\n"
        f"lg = logs.read_lcm_log({str(data / 'sil_lcm_excerpt.lcmlog')!r})\n"
        "print('lcm', sorted(lg), sum(lg.undecoded.values()))\n"
        f"cd = logs.read_candump({str(repo / 'tests' / 'protocol' / 'data' / 'sil_vcan.candump.log')!r})\n"
        "print('candump', sorted(cd), cd.n_frames)\n")
    r = subprocess.run([str(py), "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = dict(ln.split(" ", 1) for ln in r.stdout.splitlines())
    assert float(lines["csv"]) == pytest.approx(summary.summarize(csv_path).a_w_mps2, rel=1e-12)
    lg = logs.read_lcm_log(data / "sil_lcm_excerpt.lcmlog")          # the same, from the source tree
    cd = logs.read_candump(repo / "tests" / "protocol" / "data" / "sil_vcan.candump.log")
    assert lines["lcm"] == f"{sorted(lg)} {sum(lg.undecoded.values())}" and "SEAT_PLANT_STATE" in lines["lcm"]
    assert lines["candump"] == f"{sorted(cd)} {cd.n_frames}" and "SEAT_DAMPER_CMD" in lines["candump"]
    r = subprocess.run([str(venv / "bin" / "seat-analysis"), "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.startswith("seat-analysis ")


def test_logger_csv_with_bom_and_crlf(tmp_path):
    """A spreadsheet/logger export: UTF-8 byte-order mark and CRLF line ends; same a_w as the plain file."""
    t = np.arange(int(10 * 512)) / 512.0
    rows = "".join(f"{a:.9g},{b:.9g}\r\n" for a, b in zip(t, seat_signal(t)))
    plain, bom = tmp_path / "plain.csv", tmp_path / "bom.csv"
    plain.write_text("time,accZ\n" + rows.replace("\r\n", "\n"))
    bom.write_bytes(("\ufefftime,accZ\r\n" + rows).encode("utf-8"))
    a = summary.summarize(plain, time_col="time", acc_col="accZ")
    b = summary.summarize(bom, time_col="time", acc_col="accZ")
    assert b.a_w_mps2 == a.a_w_mps2 and b.n_samples == a.n_samples


def test_a_dc_coupled_logger_with_1_g_gives_the_figures_of_the_vibration(tmp_path, capsys):
    """A data logger whose accelerometer is DC-coupled logs the vibration plus 1 g (and an offset on the floor
    channel). The weightings' band-limiting passes no DC, so ISO 2631-1 and -5 figures are those of the vibration
    alone; a causal filter started at rest would instead turn the 1 g into a start transient (a_w +70 %, VDV x5
    on this record). Reference: the same log without the offset."""
    t = np.arange(int(DURATION_S * 512)) / 512.0
    paths = {}
    for name, g, off in (("ac", 0.0, 0.0), ("dc", 9.80665, -0.37)):
        p = tmp_path / f"{name}.csv"
        with open(p, "w") as fh:
            fh.write("time,accZ,accFloorZ\n")
            np.savetxt(fh, np.column_stack([t, seat_signal(t) + g, floor_signal(t) + g + off]), fmt="%.9g",
                       delimiter=",")
        paths[name] = p
    out = {}
    for name, p in paths.items():
        assert cli.main(["summary", "--json", str(p), "--time-col", "time", "--acc-col", "accZ",
                         "--floor-col", "accFloorZ"]) == 0
        out[name] = json.loads(capsys.readouterr().out)[0]
    for k in ("a_w_mps2", "rms_mps2", "vdv_mps175", "mtvv_mps2", "crest_factor", "iso2631_5_dz_mps2",
              "floor_a_w_mps2", "seat_factor", "psd_peak_m2ps3"):
        assert out["dc"][k] == pytest.approx(out["ac"][k], rel=1e-6), k
    assert out["ac"]["a_w_mps2"] == pytest.approx(A_W_TABLE, rel=0.02)
    note = next(n for n in out["dc"]["notes"] if n.startswith("mean removed"))
    assert "seat 9.807 m/s^2" in note and "floor 9.437 m/s^2" in note
