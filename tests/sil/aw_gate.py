#!/usr/bin/env python3
"""a_w gate of a SIL run with `seat-analysis check` (the CI gate of the analysis package).

The limit is not a magic number: it is 1.05 x the a_w of the paper's idealised controller
(`roller_plant --controller float`: exact double-precision fuzzy on the true deflection and rate) for the same
seat, seed and duration, run here. The firmware over the bus (fixed point, 1 um sensor, filtered
differentiator, transport) must not ride more than 5 % worse than the ideal it implements.

    aw_gate.py --build DIR --sil-dir DIR [--seat sas_qzss --duration 10 --seed 3]
"""
import argparse
import json
import os
import subprocess
import sys

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ap = argparse.ArgumentParser()
ap.add_argument("--build", required=True)
ap.add_argument("--sil-dir", required=True, help="a tools/sil --out directory (plant.csv)")
ap.add_argument("--seat", default="sas_qzss")
ap.add_argument("--duration", default="10")
ap.add_argument("--seed", default="3")
ap.add_argument("--margin", type=float, default=1.05)
a = ap.parse_args()
exe = os.path.join(TOP, ".venv", "bin", "seat-analysis")
ref = os.path.join(a.sil_dir, "float_reference.csv")
subprocess.run([os.path.join(a.build, "bin", "roller_plant"), "--seat", a.seat, "--controller", "float",
                "--duration", a.duration, "--seed", a.seed, "--out", ref], check=True)
s = json.loads(subprocess.run([exe, "summary", "--json", ref], check=True, capture_output=True, text=True).stdout)
limit = a.margin * s[0]["a_w_mps2"]
print(f"aw_gate: idealised float controller a_w = {s[0]['a_w_mps2']:.4f} m/s^2 -> limit {limit:.4f} m/s^2")
sys.exit(subprocess.run([exe, "check", os.path.join(a.sil_dir, "plant.csv"), "--max-aw", f"{limit:.6f}"]).returncode)
