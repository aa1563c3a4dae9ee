"""``tools/seat_bench``: the seat bench's command line.

    tools/seat_bench [--class EMn | --floor LOG [--time-col NAME] [--floor-col NAME]] [--seats S ...]
                     [--specs FCL ...] [--bus lcm|vcan] [--quick] [--workers N] -o DIR

Bad input: one line on stderr naming the option, file or field and the allowed range, exit 2, nothing written.
Exit 0 when every run finished, 1 when a run failed (listed in bench.md, the others reported).
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.cli_parser import Parser
from seat_toolkit.experiment import paths
from seat_toolkit.seat_bench import limits
from seat_toolkit.seat_bench.bench import BenchConfig, run_bench
from seat_toolkit.seat_bench.floor_log import BenchError, prepare_floor_log
from seat_toolkit.seat_bench.plant import candidates
from seat_toolkit.seat_bench.report import OUTPUTS, write_outputs

SEATS = ("ps", "ps_qzss", "sas", "sas_qzss")


def parser() -> Parser:
    ap = Parser(
        prog="tools/seat_bench", description="The seat alone on a prescribed floor, evaluated per ISO 10326-1: "
        "SEAT factor (light and heavy test person), damping test at resonance (inert mass), transmissibility "
        "curve (H1 with coherence), end stops and travel, for every seat x rule table. Writes DIR/bench.csv, "
        "DIR/bench.md, DIR/index.html and the plots.")
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--class", dest="cls", metavar="EMn",
                     help=f"ISO 7096 input spectral class of the SEAT runs (default {limits.default_class()}, "
                          "the soil-compactor class: see REFERENCE.md)")
    src.add_argument("--floor", metavar="LOG", help="a measured floor log instead of a class: a CSV (>= 160 Hz, "
                     "header), ASAM MDF4 or the plant's record; resampled to 1 kHz")
    ap.add_argument("--time-col", help="CSV floor log: the time column, s (default t_s)")
    ap.add_argument("--floor-col", help="CSV/MDF floor log: the floor acceleration, m/s^2 "
                    "(default floor_acc_mps2 or cab_floor_acc_mps2)")
    ap.add_argument("--seats", nargs="+", choices=SEATS, help="the seats (default all four)")
    ap.add_argument("--specs", nargs="+", metavar="FCL", help="rule tables of the semi-active seats "
                    "(default every firmware/config/*.fcl)")
    ap.add_argument("--bus", choices=("lcm", "vcan"), help="run the firmware tables over the SIL on this bus")
    ap.add_argument("--quick", action="store_true", help="short runs for a check (10 s SEAT runs, 1 seed, "
                    "0.5 Hz sweep step, 30 s broadband)")
    ap.add_argument("--duration", type=float, default=None, help="length of each SEAT run on a class, s "
                    "(default 60; 10 with --quick)")
    ap.add_argument("--stroke-mm", type=float, default=80.0, help="the suspension stroke whose 40 %% is the damping "
                    "test's platform peak-to-peak displacement, mm (default 80: twice the calibrated end_stop_m)")
    ap.add_argument("--workers", type=int, default=2, help="plant runs at a time (default 2)")
    ap.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder")
    return ap


def _check(a) -> None:
    """The options' ranges (before anything is written)."""
    if (a.time_col or a.floor_col) and not a.floor:
        raise BenchError("--time-col/--floor-col: apply to --floor LOG only")
    if a.cls is not None and a.cls not in limits.classes():
        raise BenchError(f"--class {a.cls}: unknown input spectral class; allowed {', '.join(limits.classes())}")
    if a.duration is not None and not (1.0 <= a.duration <= 3600.0):
        raise BenchError(f"--duration {a.duration:g}: allowed 1 to 3600 s")
    if not 1.0 <= a.stroke_mm <= 500.0:
        raise BenchError(f"--stroke-mm {a.stroke_mm:g}: allowed 1 to 500 mm")
    if not 1 <= a.workers <= 64:
        raise BenchError(f"--workers {a.workers}: allowed 1 to 64")
    for s in a.specs or ():
        if not Path(s).is_file():
            raise BenchError(f"--specs {s}: no such FCL file")
    out = Path(a.out)
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise BenchError(f"-o {out}: exists and is not a folder")
    for name in OUTPUTS + (("floors/field_floor.csv",) if a.floor else ()):
        why = files.refusal(out / name)
        if why:
            raise BenchError(f"-o {out}: {name} {why}")
    plant = paths.plant_path()
    if not plant.exists():
        raise BenchError(f"{plant}: no roller_plant; build it (cmake --build --preset release --target roller_plant)")


def config(a) -> BenchConfig:
    """The bench's choices from the options."""
    if a.quick:
        return BenchConfig(duration_s=a.duration or 10.0, seeds=(1,), sweep_hz=(0.5, 4.0, 0.5), settle_s=6.0,
                           broadband_s=30.0, workers=a.workers, stroke_m=a.stroke_mm / 1000.0)
    return BenchConfig(duration_s=a.duration or 60.0, workers=a.workers, stroke_m=a.stroke_mm / 1000.0)


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    t0 = time.monotonic()
    try:
        _check(a)
        from seat_toolkit import fcl as fcl_lib

        for s in a.specs or ():
            try:
                fcl_lib.load(Path(s))
            except Exception as e:  # noqa: BLE001 - the FCL reader's errors name the line
                raise BenchError(f"--specs {s}: {str(e).splitlines()[0] if str(e) else type(e).__name__}") from None
        with tempfile.TemporaryDirectory(prefix="seat_bench_floor.") as tmp:
            floor_file = None
            if a.floor:
                floor_file = Path(tmp) / "field_floor.csv"
                info = prepare_floor_log(a.floor, floor_file, a.time_col, a.floor_col)
            try:
                cands = candidates(a.seats, a.specs, bus=a.bus)
            except Exception as e:  # noqa: BLE001 - a table's firmware build (CandidateError and its kin)
                code = getattr(e, "exit_code", 1)
                print(f"seat_bench: building the firmware of a table failed: {e}".splitlines()[0], file=sys.stderr)
                return code if code in (1, 2) else 1
            out = Path(a.out)
            out.mkdir(parents=True, exist_ok=True)
            if floor_file is not None:   # the resampled log kept beside the results
                (out / "floors").mkdir(exist_ok=True)
                kept = out / "floors" / "field_floor.csv"
                files.copy_atomic(floor_file, kept)
                floor_file = kept
            res = run_bench(cands, out, a.cls, str(floor_file) if floor_file else None,
                            f"log:{Path(a.floor).name} ({info['fs_in_hz']:.6g} Hz -> 1 kHz, mean {info['mean_removed_mps2']:.3g} "
                            "m/s^2 removed)" if a.floor else None,
                            config(a))
    except BenchError as e:
        print(f"seat_bench: {e}", file=sys.stderr)
        return 2
    cls = None if a.floor else (a.cls or limits.default_class())
    written = write_outputs(res, a.out, cls)
    print(f"seat_bench: {len(res.rows)} rows, {len(res.failures)} failed runs, {time.monotonic() - t0:.1f} s wall; "
          f"{written['md']}")
    return 1 if res.failures else 0


if __name__ == "__main__":
    sys.exit(main())
