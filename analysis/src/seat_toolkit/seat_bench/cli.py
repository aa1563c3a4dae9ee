"""``tools/seat_bench``: the seat bench's command line.

    tools/seat_bench [--class EMn | --floor LOG [--time-col NAME] [--floor-col NAME]] [--seats S ...]
                     [--specs FCL ...] [--bus lcm|vcan] [--quick] [--workers N | --scheduler ADDR] -o DIR

The runs go through the sweep's runner (:func:`seat_toolkit.experiment.sweep.run_batch`): ``--workers`` threads on
this machine (default 2) or the workers of the Dask scheduler ``--scheduler`` (they must see this checkout's plants
and the floor files at the same paths). The outputs are built in a temporary folder beside DIR and moved into DIR at
the end (:class:`seat_toolkit.files.StagedFolder`).

Bad input: one line on stderr naming the option, file or field and the allowed range, exit 2, nothing written.
Exit 0 when every run finished, 1 when a run failed (listed in bench.md, the others reported). SIGINT, SIGTERM,
SIGHUP: the running plants killed, one line (``seat_bench: interrupted by SIGINT; nothing written``), exit
130/143/129; DIR as it was (a new DIR not created, an earlier bench's files untouched).
"""
from __future__ import annotations

import signal
import sys
import time
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.cli_parser import Parser
from seat_toolkit.experiment import cli_options, paths
from seat_toolkit.seat_bench import limits
from seat_toolkit.seat_bench.bench import BenchConfig, run_bench
from seat_toolkit.seat_bench.floor_log import BenchError, prepare_floor_log
from seat_toolkit.seat_bench.plant import candidates
from seat_toolkit.seat_bench.report import OUTPUTS, write_outputs

SEATS = ("ps", "ps_qzss", "sas", "sas_qzss")
#: every name a bench writes in DIR (``floors/`` a folder of floor files)
OUTPUT_NAMES = OUTPUTS + ("floors/broadband_0.5-20Hz.csv", "floors/field_floor.csv")


def outputs_problem(out_dir) -> str | None:
    """One line naming an output of :data:`OUTPUT_NAMES` in ``out_dir`` that the bench would not replace
    (:func:`seat_toolkit.experiment.cli_options.files_problem`; ``floors`` not a folder), or None."""
    out = Path(out_dir)
    floors = out / "floors"
    if floors.is_symlink() or (floors.exists() and not floors.is_dir()):
        return f"-o {out}: floors is not a folder (the bench neither replaces nor follows it)"
    return cli_options.files_problem(OUTPUT_NAMES)(out)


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
    cli_options.add_shared(ap, out_help="output folder", workers_default=2, plant=False, progress=False)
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
    problem = cli_options.out_problem(a.out) or outputs_problem(out)
    if problem:
        raise BenchError(problem)
    plant = paths.plant_path()
    if not plant.exists():
        raise BenchError(f"{plant}: no roller_plant; build it (cmake --build --preset release --target roller_plant)")


def config(a) -> BenchConfig:
    """The bench's choices from the options."""
    if a.quick:
        return BenchConfig(duration_s=a.duration or 10.0, seeds=(1,), sweep_hz=(0.5, 4.0, 0.5), settle_s=6.0,
                           broadband_s=30.0, workers=a.workers, stroke_m=a.stroke_mm / 1000.0)
    return BenchConfig(duration_s=a.duration or 60.0, workers=a.workers, stroke_m=a.stroke_mm / 1000.0)


def _main(argv) -> int:
    """The bench under the stop signals' handlers: a stop is one line and exit 128 + N, nothing left behind."""
    from seat_toolkit.experiment.sweep import Interrupted

    a = parser().parse_args(argv)
    state = {"committed": False}
    try:
        return _bench(a, state)
    except Interrupted as e:
        tail = f"the bench was complete and is in {a.out}" if state["committed"] else "nothing written"
        print(f"seat_bench: interrupted by {signal.Signals(e.signum).name}; {tail}", file=sys.stderr)
        return 128 + e.signum


def _bench(a, state: dict) -> int:
    t0 = time.monotonic()
    stage = None
    try:
        _check(a)
        from seat_toolkit import fcl as fcl_lib

        for s in a.specs or ():
            try:
                fcl_lib.load(Path(s))
            except Exception as e:  # noqa: BLE001 - the FCL reader's errors name the line
                raise BenchError(f"--specs {s}: {str(e).splitlines()[0] if str(e) else type(e).__name__}") from None
        stage = files.StagedFolder(a.out, "seat_bench", outputs_problem)
        floor_file = None
        if a.floor:   # the resampled log kept beside the results
            floor_file = stage.tmp / "floors" / "field_floor.csv"
            floor_file.parent.mkdir()
            info = prepare_floor_log(a.floor, floor_file, a.time_col, a.floor_col)
        try:
            cands = candidates(a.seats, a.specs, bus=a.bus)
        except Exception as e:  # noqa: BLE001 - a table's firmware build (CandidateError and its kin)
            code = getattr(e, "exit_code", 1)
            print(f"seat_bench: building the firmware of a table failed: {e}".splitlines()[0], file=sys.stderr)
            return code if code in (1, 2) else 1
        res = run_bench(cands, stage.tmp, a.cls, str(floor_file) if floor_file else None,
                        f"log:{Path(a.floor).name} ({info['fs_in_hz']:.6g} Hz -> 1 kHz, mean {info['mean_removed_mps2']:.3g} "
                        "m/s^2 removed)" if a.floor else None,
                        config(a), scheduler=a.scheduler)
        cls = None if a.floor else (a.cls or limits.default_class())
        write_outputs(res, stage.tmp, cls)
        try:
            stage.commit()
        except OSError as e:       # an output name in the way since the check (nothing moved)
            raise BenchError(str(e)) from None
        state["committed"] = True
    except BenchError as e:
        print(f"seat_bench: {e}", file=sys.stderr)
        return 2
    finally:
        if stage is not None:
            stage.discard()
    print(f"seat_bench: {len(res.rows)} rows, {len(res.failures)} failed runs, {time.monotonic() - t0:.1f} s wall; "
          f"{Path(a.out) / 'bench.md'}")
    return 1 if res.failures else 0


def main(argv=None) -> int:
    """``tools/seat_bench``; SIGINT, SIGTERM, SIGHUP stop it cleanly (:func:`seat_toolkit.experiment.sweep.
    run_stoppable`'s handlers): the running plants killed, one line, exit 130/143/129, DIR as it was."""
    from seat_toolkit.experiment.sweep import run_stoppable

    return run_stoppable("seat_bench", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
