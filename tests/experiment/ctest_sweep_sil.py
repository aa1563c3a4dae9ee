"""tools/sweep over the SIL (transport = "sil-lcm") with a driver mass and a ``set`` key: each row equals a single
``tools/sil`` run of the same mass and key (an independent reference: the metrics computed here from that run's
own plant CSV with the analysis package's public API), and the mass and key reached the plant (the kept run's
meta data holds them; the two masses give different rows). LCM udpm on loopback, as tools/sil runs it; 2 s runs."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import json
import os
import subprocess

import numpy as np
import pytest
from exp_common import BUILD, ROOT, read_csv_rows, tool

DURATION_S = 2
SPEC = f"""
[fixed]
seat = "sas"
duration = {DURATION_S}
seed = 3
transport = "sil-lcm"
[fixed.set]
"seat.k_s_Npm" = 6500
[vary]
driver_mass = [60, 100]
[options]
keep_csv = true
"""


def single_sil(tmp: Path, mass_kg: float) -> dict:
    """One tools/sil run (LCM) of the spec's point at `mass_kg`: a_w (Wk), PSD peak and max |deflection| of its
    plant CSV, computed here."""
    from seat_toolkit.analysis import iso2631, spectral

    out = tmp / f"sil_{mass_kg:g}"
    p = subprocess.run([str(ROOT / "tools" / "sil"), "--bus", "lcm", "--seat", "sas", "--duration", str(DURATION_S),
                        "--seed", "3", "--build", BUILD, "--set", f"seat.mass_kg={mass_kg:g}",
                        "--set", "seat.k_s_Npm=6500", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    d = np.genfromtxt(out / "plant.csv", delimiter=",", names=True, comments="#")
    fs = 1.0 / np.median(np.diff(d["t_s"]))
    f, pxx = spectral.psd(d["seat_acc_mps2"], fs, resolution_hz=max(0.1, fs / len(d)))
    fp, pp = spectral.peak(f, pxx, band=(0.5, 4.0))
    return {"a_w": float(iso2631.a_w(d["seat_acc_mps2"], fs, weighting="Wk")), "psd_peak_hz": float(fp),
            "psd_peak": float(pp), "defl_max_abs": float(np.max(np.abs(d["seat_defl_m"])))}


def test_sil_sweep_with_driver_mass_and_set_equals_single_sil_runs(tmp_path):
    (tmp_path / "spec.toml").write_text(SPEC)
    p = tool("sweep", tmp_path / "spec.toml", "--workers", 1, "-o", tmp_path / "out", "--no-progress")
    assert p.returncode == 0, p.stderr
    rows = read_csv_rows(tmp_path / "out" / "results.csv")
    assert [float(r["driver_mass"]) for r in rows] == [60.0, 100.0], rows
    for r in rows:
        assert r["status"] == "ok" and r["transport"] == "sil-lcm", r
        assert r["sil_bus"].startswith("lcm:") and r["sil_bit_identical"] == "True" and r["sil_misses"] == "0", r
        mass = float(r["driver_mass"])
        meta = json.loads(Path(r["csv"] + ".meta.json").read_text())      # the plant's own record of its input
        assert meta["config"]["seat"]["mass_kg"] == mass and meta["config"]["seat"]["k_s_Npm"] == 6500.0, meta
        ref = single_sil(tmp_path, mass)
        assert float(r["a_w_mps2"]) == pytest.approx(ref["a_w"], rel=1e-12), r["label"]
        assert float(r["psd_peak_m2ps3"]) == pytest.approx(ref["psd_peak"], rel=1e-12), r["label"]
        assert float(r["psd_peak_hz"]) == pytest.approx(ref["psd_peak_hz"], rel=1e-12), r["label"]
        assert float(r["defl_max_abs_m"]) == pytest.approx(ref["defl_max_abs"], rel=1e-12), r["label"]
    # the mass changed the ride: the two rows are not one run twice
    assert rows[0]["a_w_mps2"] != rows[1]["a_w_mps2"] and rows[0]["defl_max_abs_m"] != rows[1]["defl_max_abs_m"]
    assert os.path.isfile(tmp_path / "out" / "results.parquet")
