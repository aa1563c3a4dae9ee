"""The experiment of ``tools/experiment`` (after bootstrap + build): paper point, Fig. 10 sweeps, report.

Steps, all runs as Dask tasks on one cluster (:mod:`seat_toolkit.experiment.sweep`):

1. The paper's operating point (Tab. 3-6 defaults of the plant: v0 = 1.67 m/s, f = 28 Hz, m_s = 85 kg,
   the paper's road), four seats, ``duration`` s (60 s: the PSD resolves 0.1 Hz). ``ps``/``ps_qzss`` run in
   the plant; ``sas``/``sas_qzss`` run the ECU firmware over the SIL (:mod:`seat_toolkit.sil`, ``--bus lcm``, lockstep;
   ``--bus vcan`` for SocketCAN; ``--fast``: the plant's in-process ``--controller firmware``). Plus the
   paper's idealised ``float`` controller for both semi-active seats.
2. The Fig. 10 sweeps (``specs/fig10_mass.toml``, ``specs/fig10_speed.toml``) through ``tools/sweep``'s engine.
   Steps 1-2 use the ``paper`` profile (the paper-literal plant).
3. The recommendation (:mod:`seat_toolkit.experiment.recommend`): the ``calibrated`` profile, passive seats and
   each semi-active seat with every checked-in FCL as its fixed-point firmware, on the Fig. 10 grids with road
   seeds 1-3 (60 s runs); one sweep per plant binary (a candidate's firmware build), ``calibrated/<fcl stem>/``.
4. The report (:mod:`seat_toolkit.experiment.report`): ``index.html`` (led by the recommendation), ``summary.json``,
   ``comparison.md`` (paper profile vs the paper), ``recommendation.md`` (calibrated profile), run CSVs,
   ``sweeps/``, ``calibrated/candidates.csv`` (one row per seat x candidate) and
   ``calibrated/<fcl stem or default>/results.{csv,parquet}``.

``--quick``: 20 s runs at the paper point, 10 s sweep runs at 3 masses and 3 speeds (for the ctest); the
recommendation on 3 masses + 3 speeds, 10 s runs, seeds 1-3.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.experiment import bench_step, check, cli_options, paths, recommend, recommend_report, report
from seat_toolkit.experiment.spec import Spec, build_runs, make_run
from seat_toolkit.experiment.sweep import dask_client, run_stoppable, run_sweep

SPECS = Path(__file__).resolve().parent / "specs"
#: The folders of tools/experiment's other steps in ``-o DIR`` (controller surface, sensitivity study): the
#: report replaces DIR but keeps these.
KEPT = check.KEPT


def paper_point_spec(duration_s: float, seed: int, mode: str) -> tuple:
    """Runs at the paper point: (Spec, {config name: Run}). ``mode``: ``lcm``, ``vcan`` or ``fast``."""
    base = {"duration": float(duration_s), "seed": int(seed)}
    sas_path = {"lcm": {"transport": "sil-lcm"}, "vcan": {"transport": "sil-vcan"},
                "fast": {"controller": "firmware"}}[mode]
    configs = {
        "ps": make_run({**base, "seat": "ps"}),
        "sas": make_run({**base, "seat": "sas", **sas_path}),
        "ps_qzss": make_run({**base, "seat": "ps_qzss"}),
        "sas_qzss": make_run({**base, "seat": "sas_qzss", **sas_path}),
        "sas_float": make_run({**base, "seat": "sas", "controller": "float"}),
        "sas_qzss_float": make_run({**base, "seat": "sas_qzss", "controller": "float"}),
    }
    return Spec(runs=list(configs.values()), keep_csv=True, source="paper point"), configs


def sweep_spec(name: str, quick: bool) -> Spec:
    """A Fig. 10 sweep spec from ``specs/NAME.toml``; ``quick`` coarsens it (3 values, 10 s runs)."""
    path = SPECS / f"{name}.toml"
    text = path.read_text()
    doc = tomllib.loads(text)
    if quick:
        doc["fixed"]["duration"] = 10.0
        if "driver_mass" in doc["vary"]:
            doc["vary"]["driver_mass"] = [60.0, 80.0, 100.0]
        if "speed" in doc["vary"]:
            doc["vary"]["speed"] = [1.0, 3.0, 5.0]
        text = ""
    return build_runs(doc, text, str(path))


def git_describe() -> str:
    try:
        return subprocess.run(["git", "-C", str(paths.ROOT), "describe", "--always", "--dirty"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def replace_report(tmp: Path, out: Path) -> None:
    """Make the finished report ``tmp`` the folder ``out``, keeping ``out``'s :data:`KEPT` folders.

    Parameters
    ----------
    tmp : Path
        The report just written (a folder next to ``out``).
    out : Path
        The report folder (``-o``); replaced, except its ``controller/`` and ``sensitivity/`` (moved into the
        new report) that tools/experiment's other steps wrote there.
    """
    files.replace_folder(tmp, out, keep=KEPT)


def run_recommendation(plan: list, work: Path, client, plant: str, progress: bool) -> tuple:
    """Run :func:`seat_toolkit.experiment.recommend.build_plan`'s groups, one sweep per plant binary (each
    candidate's firmware build; ``plant`` for the group without one) in ``work/calibrated/<group>/``.

    Returns
    -------
    (rows, index) : (list, list)
        The result rows and their ``(candidate key, point, seed)``, in the plan's order.
    """
    rows, index = [], []
    total = sum(len(g["spec"].runs) for g in plan)
    for g in plan:
        rows += run_sweep(g["spec"], work / "calibrated" / g["name"], client=client, plant=g["plant"] or plant,
                          progress=progress, desc=f"recommendation, calibrated profile, {g['name']} plant "
                                                  f"({len(g['spec'].runs)} of {total} runs)")
        index += g["index"]
    return rows, index


def write_recommendation(tmp: Path, rec: dict, plan: list, work: Path) -> None:
    """``recommendation.md``, ``calibrated/candidates.csv`` and each group's ``calibrated/<group>/results.*``
    into the report folder ``tmp``."""
    (tmp / "recommendation.md").write_text(rec["markdown"])
    (tmp / "calibrated").mkdir()
    recommend_report.write_csv(rec["table"], tmp / "calibrated" / "candidates.csv")
    for g in plan:
        for f in ("results.csv", "results.parquet"):
            if (work / "calibrated" / g["name"] / f).exists():
                (tmp / "calibrated" / g["name"]).mkdir(exist_ok=True)
                shutil.copy2(work / "calibrated" / g["name"] / f, tmp / "calibrated" / g["name"] / f)


def floor_problem(a) -> str | None:
    """One line when ``--floor``/``--time-col``/``--floor-col`` are bad (the log read and checked now, before
    anything is built or written), or None."""
    if a.floor is None:
        return "--time-col/--floor-col go with --floor" if (a.time_col or a.floor_col) else None
    if a.no_bench:
        return "--floor needs the bench: drop --no-bench"
    from seat_toolkit.seat_bench import BenchError
    from seat_toolkit.seat_bench.floor_log import read_floor_log

    try:
        read_floor_log(a.floor, a.time_col, a.floor_col)
    except BenchError as e:
        return str(e)
    return None


def run_bench(a, work: Path, plant: str, timings: dict) -> dict | None:
    """Step 4: the seat bench (:mod:`seat_toolkit.experiment.bench_step`) into ``work/bench``, or None (``--no-bench``)."""
    if a.no_bench:
        return None
    t0 = time.perf_counter()
    if (work / "bench").exists():
        shutil.rmtree(work / "bench")
    bench = bench_step.run(work / "bench", a.quick, plant, a.floor, a.time_col, a.floor_col, a.workers)
    timings["bench_s"] = round(time.perf_counter() - t0, 1)
    return bench


def print_outcome(rec: dict | None, out: Path, timings: dict, failed: list, measured_floor: bool) -> None:
    """The experiment's last lines on stdout: the recommendation, the baselines' verdicts, the report's files."""
    if rec:
        print(f"experiment: recommendation ({'measured floor' if measured_floor else recommend.PROFILE + ' profile'}): "
              f"{rec['sentence']}")
        for v in rec["recommendation"].get("baselines", []):
            print(f"experiment: {v['sentence']}")
    print(f"experiment: report {out / 'index.html'}, {out / 'comparison.md'}"
          f"{', ' + str(out / 'recommendation.md') if rec else ''} ({timings['experiment_total_s']} s"
          f"{', ' + str(len(failed)) + ' failed runs (listed in summary.json)' if failed else ''})")


def build_parser() -> cli_options.Parser:
    """The command line of ``tools/experiment``: every option but ``--build-dir`` (the launcher's)."""
    ap = cli_options.Parser(prog="tools/experiment", description="paper reproduction + sweeps + report")
    out_help = ("report folder: a new name, an empty folder or a previous report (a link, file, FIFO, device or "
                "other folder is refused, a link not followed; the report replaces the folder but keeps its "
                + "/ and ".join(KEPT) + "/, which tools/experiment writes there)")
    cli_options.add_shared(ap, out_help=out_help, out_default=str(paths.ROOT / "out" / "experiment"))
    ap.add_argument("--quick", action="store_true", help="reduced run (20 s paper point, coarse 10 s sweeps)")
    ap.add_argument("--fast", action="store_true", help="sas* in-process (--controller firmware), no SIL")
    ap.add_argument("--bus", choices=("lcm", "vcan"), default="lcm", help="SIL bus for the sas* runs")
    ap.add_argument("--duration", type=float, help="paper-point run length, s (default 60, quick 20)")
    ap.add_argument("--seed", type=int, default=1,
                    help="road seed, in the plant's range of sim.seed (plant_sim/src/params.h; default 1)")
    ap.add_argument("--no-sweeps", action="store_true", help="skip the Fig. 10 sweeps")
    ap.add_argument("--no-recommendation", action="store_true",
                    help="skip the calibrated-profile recommendation (step 3)")
    ap.add_argument("--no-bench", action="store_true",
                    help="skip the seat bench (the seat alone on the soil-compactor class input, step 4)")
    ap.add_argument("--floor", metavar="LOG",
                    help="a measured cab-floor log (any log seat-analysis reads: CSV >= 160 Hz, MDF4, a plant "
                         "record; >= 10 s): the bench runs on it instead of the class input and its ranking is "
                         "the recommendation (the roller's stays beside it)")
    ap.add_argument("--time-col", metavar="NAME", help="with --floor: the log's time column (default: sniffed)")
    ap.add_argument("--floor-col", metavar="NAME",
                    help="with --floor: the log's vertical floor acceleration column, m/s^2 (default: sniffed)")
    ap.add_argument("--strict", action="store_true", help="exit 1 when any run failed (default: report them, exit 0)")
    ap.add_argument("--check", action="store_true",
                    help="check every option (--scheduler as Dask parses it, --seed in the plant's range, "
                         "--workers >= 1, -o, a --plant given; not the default plant, built next) and exit "
                         "without building, running or writing anything: prints ok and exits 0, or one line "
                         "and exit 2")
    ap.add_argument("--print-out", action="store_true",
                    help="with --check: print the folder -o names instead of ok (nothing without -o); "
                         "tools/experiment puts the other steps' controller/ and sensitivity/ there")
    return ap


def main(argv=None) -> int:
    """``tools/experiment``'s Python part; a stop signal ends it cleanly, another process in its folder is
    one line (:func:`seat_toolkit.experiment.sweep.run_stoppable`)."""
    return run_stoppable("experiment", _main, argv)


def _main(argv) -> int:
    ap = build_parser()
    a = ap.parse_args(argv)
    t_start = time.perf_counter()
    out = Path(a.out)
    problem = check.options_problem(a) or cli_options.shared_problem(a, need_plant=not a.check or a.plant is not None)
    if problem:
        return ap.fail(problem)
    problem = floor_problem(a)
    if problem:
        return ap.fail(problem)
    if a.check:
        if not a.print_out:
            print("ok")
        elif a.out != ap.get_default("out"):
            print(os.path.abspath(a.out))
        return 0
    if a.print_out:
        return ap.fail("--print-out goes with --check")
    plant = cli_options.plant_of(a)
    duration = a.duration or (20.0 if a.quick else 60.0)
    mode = "fast" if a.fast else a.bus
    sil_note = ""
    ecu = Path(plant).resolve().parent / "seat_ecu_sil"   # the SIL runs the ECU binary of the plant's build
    if mode != "fast" and not os.access(ecu, os.X_OK):
        sil_note = f"{ecu} missing: sas* ran in-process (--controller firmware) instead of over the SIL"
        print(f"experiment: WARNING: {sil_note}", file=sys.stderr)
        mode = "fast"
    timings = {}
    t0 = time.perf_counter()
    try:  # builds each FCL's firmware (cached); a checked-in FCL that does not parse: one line, nothing written
        rec_cands = [] if a.no_recommendation else recommend.candidates()
    except ValueError as e:
        return ap.fail(str(e))
    if rec_cands:
        timings["firmware_builds_s"] = round(time.perf_counter() - t0, 1)
    # a fresh report folder each time (runs are cheap); the journals inside make an interrupted run resumable
    work = out.with_name(out.name + ".work")
    work.mkdir(parents=True, exist_ok=True)
    pp_spec, pp_configs = paper_point_spec(duration, a.seed, mode)
    sweeps = {} if a.no_sweeps else {n: sweep_spec(n, a.quick) for n in ("fig10_mass", "fig10_speed")}
    progress = not a.no_progress
    rec_duration = 10.0 if a.quick else 60.0
    rec_plan = recommend.build_plan(rec_cands, a.quick, rec_duration)
    with dask_client(a.scheduler, a.workers) as client:
        t0 = time.perf_counter()
        pp_rows = run_sweep(pp_spec, work / "paper_point", client=client, plant=plant, progress=progress,
                            desc=f"paper point ({duration:g} s, sas* via {'in-process firmware' if mode == 'fast' else 'SIL ' + mode})")
        timings["paper_point_s"] = round(time.perf_counter() - t0, 1)
        sweep_rows = {}
        for name, spec in sweeps.items():
            t0 = time.perf_counter()
            sweep_rows[name] = run_sweep(spec, work / name, client=client, plant=plant, progress=progress,
                                         desc=f"{name} ({len(spec.runs)} runs)")
            timings[f"{name}_s"] = round(time.perf_counter() - t0, 1)
        rec_rows, rec_index = [], []
        if rec_cands:
            t0 = time.perf_counter()
            rec_rows, rec_index = run_recommendation(rec_plan, work, client, plant, progress)
            timings["recommendation_s"] = round(time.perf_counter() - t0, 1)
    bench = run_bench(a, work, plant, timings)
    t0 = time.perf_counter()
    rec = recommend_report.summarise(rec_rows, rec_index, rec_cands, a.quick, rec_duration) if rec_cands else None
    rec = bench_step.attach(rec, bench)
    by_config = dict(zip(pp_configs, pp_rows))
    meta = {"quick": a.quick, "mode": mode, "duration_s": duration, "seed": a.seed, "plant": plant,
            "plant_sha256": paths.file_sha256(plant), "git": git_describe(), "sil_note": sil_note,
            "workers": a.workers or os.cpu_count(), "scheduler": a.scheduler or "local"}
    tmp = out.with_name(out.name + ".tmp")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    summary = report.write_report(tmp, by_config, sweep_rows, meta, timings, work, recommendation=rec)
    if rec:
        write_recommendation(tmp, rec, rec_plan, work)
    if bench:
        shutil.copytree(work / "bench", tmp / "bench")
        summary["bench"] = bench_step.summary(bench)
    timings["report_s"] = round(time.perf_counter() - t0, 1)
    timings["experiment_total_s"] = round(time.perf_counter() - t_start, 1)
    summary["timings_s"] = timings
    failed = [{"run": r.get("label"), "error": r.get("error")}
              for r in pp_rows + [r for rows in sweep_rows.values() for r in rows] + rec_rows
              if r.get("status") != "ok"]
    summary["failed_runs"] = failed
    (tmp / "summary.json").write_text(json.dumps(report.json_safe(summary), indent=2, allow_nan=False) + "\n")
    replace_report(tmp, out)
    shutil.rmtree(work, ignore_errors=True)
    print_outcome(rec, out, timings, failed, bool(a.floor))
    pp_failed = [r for r in pp_rows if r.get("status") != "ok"]
    if pp_failed:  # without the paper point there is no comparison: always an error
        print("experiment: paper-point runs failed: " + "; ".join(f"{r['label']}: {r.get('error')}" for r in pp_failed),
              file=sys.stderr)
        return 1
    return 1 if (failed and a.strict) else 0


if __name__ == "__main__":
    sys.exit(main())
