"""The plant's binary output ``roller_plant --out FILE.npy`` against its CSV output of the same run.

The reference is independent of the plant's writers: the CSV text is parsed by Python's ``float`` (correctly
rounded decimal -> double) and the ``.npy`` by ``numpy.load``; the two must hold the same doubles bit for bit
(compared as uint64, so -0.0 and 0.0 differ), under the CSV header's column names, for a passive seat and a
semi-active seat with the firmware controller. Also: the .npy header is numpy's format 1.0 (64-byte aligned),
its row count matches the meta file, a diverged run keeps ``<stem>.partial.npy`` loadable, and an output that
is not a regular file (FIFO, a link to a device) is refused with one line and exit 2, nothing created.

Named ``ctest_*`` so that the top-level pytest run does not collect it: ctest passes the plant of this build in
SEAT_PLANT.
"""
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
PLANT = os.environ.get("SEAT_PLANT", str(ROOT / "build" / "dev" / "bin" / "roller_plant"))


def _run(*args):
    return subprocess.run([PLANT, *args], capture_output=True, text=True, timeout=300)


def _csv_bits(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    data = np.array([[float(x) for x in r] for r in body], dtype=np.float64)
    return header, data


@pytest.mark.parametrize("seat,extra", [("ps", []), ("sas_qzss", ["--controller", "firmware"])])
def test_npy_equals_csv_bit_for_bit(tmp_path, seat, extra):
    common = ["--seat", seat, *extra, "--duration", "3", "--seed", "7"]
    r1 = _run(*common, "--out", str(tmp_path / "r.csv"))
    r2 = _run(*common, "--out", str(tmp_path / "r.npy"))
    assert r1.returncode == 0 and r2.returncode == 0, r1.stderr + r2.stderr
    header, data = _csv_bits(tmp_path / "r.csv")
    raw = (tmp_path / "r.npy").read_bytes()
    assert raw[:8] == b"\x93NUMPY\x01\x00"
    hlen = int.from_bytes(raw[8:10], "little")
    assert (10 + hlen) % 64 == 0 and raw[10 + hlen - 1:10 + hlen] == b"\n"
    arr = np.load(tmp_path / "r.npy", allow_pickle=False)
    assert arr.ndim == 1 and arr.dtype.names == tuple(header)
    assert all(arr.dtype[c] == np.dtype("<f8") for c in header)
    assert arr.shape[0] == data.shape[0] == 3001
    assert len(raw) == 10 + hlen + 8 * len(header) * arr.shape[0]
    for i, c in enumerate(header):
        a = np.ascontiguousarray(arr[c]).view(np.uint64)
        b = np.ascontiguousarray(data[:, i]).view(np.uint64)
        assert np.array_equal(a, b), f"column {c}: first difference at row {int(np.flatnonzero(a != b)[0])}"
    meta = json.loads((tmp_path / "r.npy.meta.json").read_text())
    assert meta["rows"] == arr.shape[0] and meta["status"] == "ok"
    assert not [p.name for p in tmp_path.iterdir() if ".tmp." in p.name]


def test_divergence_keeps_partial_npy(tmp_path):
    out = tmp_path / "div.npy"
    r = _run("--seat", "ps", "--duration", "5", "--set", "seat.defl_limit_m=0.002", "--out", str(out))
    assert r.returncode == 3, r.stderr
    assert not out.exists()
    part = tmp_path / "div.partial.npy"
    arr = np.load(part, allow_pickle=False)
    meta = json.loads((tmp_path / "div.partial.npy.meta.json").read_text())
    assert meta["status"] == "diverged" and arr.shape == (meta["rows"],) and arr.shape[0] > 1
    assert np.all(np.diff(arr["t_s"]) > 0)


def test_non_regular_npy_outputs_refused(tmp_path):
    fifo = tmp_path / "f.npy"
    os.mkfifo(fifo)
    dev = tmp_path / "d.npy"
    dev.symlink_to("/dev/null")
    before = sorted(p.name for p in tmp_path.iterdir())
    for target, what in ((fifo, "is a FIFO"), (dev, "is a device")):
        r = _run("--seat", "ps", "--duration", "0.1", "--out", str(target))
        assert r.returncode == 2, r.stderr
        assert r.stderr.count("\n") == 1 and what in r.stderr and ".npy output must be a regular file" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_help_documents_npy():
    r = _run("--help")
    assert r.returncode == 0 and "FILE.npy" in r.stdout and "NumPy .npy" in r.stdout


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
