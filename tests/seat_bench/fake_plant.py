"""A stand-in for ``roller_plant --floor`` in the bench's tests: a linear 1-DOF seat (mass = --driver-mass,
K_NPM, C_NSPM) in relative coordinates on the floor, solved by scipy.signal.lsim (linear interpolation of the
floor between samples), writing the record the plant writes on ``--floor`` (every column of the generated
record, :data:`seat_toolkit.logs.PLANT_COLUMNS`, in its order: no drum, no road, the damper's coefficient on a
semi-active seat) and its meta side file; ``$FAKE_PLANT_DROP`` (comma-separated names) leaves columns out. Not
the plant's model: the tests compare the bench's analysis of its records with the closed-form 1-DOF results."""
import json
import math
import os
import sys

import numpy as np
from scipy import signal

from seat_toolkit.logs import PLANT_COLUMNS

K_NPM = 6000.0
C_NSPM = 300.0
FS_HZ = 1000.0


def floor_of(src: str, duration_s, seed: int):
    if src.startswith("sine:"):
        _, f, a = src.split(":")
        t = np.arange(int(round(float(duration_s) * FS_HZ)) + 1) / FS_HZ
        return t, float(a) * np.sin(2 * math.pi * float(f) * t)
    if src.startswith("iso7096:"):
        t = np.arange(int(round(float(duration_s) * FS_HZ)) + 1) / FS_HZ
        sos = signal.butter(4, (1.0, 10.0), btype="bandpass", fs=FS_HZ, output="sos")
        x = signal.sosfilt(sos, np.random.default_rng(seed).standard_normal(t.size))
        return t, x / np.sqrt(np.mean(x * x)) * 1.5
    d = np.loadtxt(src, delimiter=",", skiprows=1)
    return d[:, 0], d[:, 1]


def main(argv):
    opts = {argv[i]: argv[i + 1] for i in range(1, len(argv) - 1, 2) if argv[i].startswith("--")}
    m = float(opts["--driver-mass"])
    t, a = floor_of(opts["--floor"], opts.get("--duration"), int(opts.get("--seed", "1")))
    sys_ = signal.StateSpace([[0, 1], [-K_NPM / m, -C_NSPM / m]], [[0], [-1]],
                             [[-K_NPM / m, -C_NSPM / m], [1, 0], [0, 1]], [[0], [0], [0]])
    _, y, _ = signal.lsim(sys_, a, t)
    drop = set(os.environ.get("FAKE_PLANT_DROP", "").split(","))    # a broken plant for the reader's tests
    rec = np.zeros(t.size, dtype=[(n, "<f8") for n in PLANT_COLUMNS if n not in drop])   # drum, road: 0
    rec["t_s"], rec["seat_acc_mps2"], rec["cab_floor_acc_mps2"] = t, y[:, 0], a
    c_semi = C_NSPM if opts.get("--seat", "").startswith("sas") else 0.0
    for n, v in (("seat_defl_m", y[:, 1]), ("seat_rate_mps", y[:, 2]), ("c_semi_Nspm", c_semi)):
        if n not in drop:
            rec[n] = v
    out = opts["--out"]
    np.save(out, rec)
    with open(out + ".meta.json", "w") as f:
        json.dump({"plant": "fake", "rows": int(t.size), "sample_rate_hz": FS_HZ,
                   "end_stops": {"enabled": False, "impacts": 0, "peak_force_N": 0.0}}, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
