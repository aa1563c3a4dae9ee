"""``plant_sim/run_sensitivity``: one-at-a-time sensitivity study of the roller plant about the paper's point.

Usage
-----
    plant_sim/run_sensitivity [--set-name full|modest|quick] [--quick] [--only REGEX] [--duration S]
                              [--seed N] [--seeds N] [--workers N] [--plant PATH] [--out DIR] [--no-plots]
                              [--no-decompose] [--list]

Each *variation* changes one of the model's readings or estimates named in ``plant_sim/MODEL.md`` (road
reading/class, enveloping, left/right correlation, cab-mount damping, exciter, drum soil, soil renewal,
inertias, wheel soil, actuator lag, end stops, speed) through ``roller_plant --set key=value`` and nothing
else; the plant source and ``config/paper_roller.toml`` are not touched.  Every variation runs the four
seats (``sas*`` with the paper's idealised ``float`` controller, some also with ``firmware``), each as the
full run and decomposed into *road only* (exciter off) and *exciter only* (road off).  At the paper point
the four seats also run with ``--seeds`` road seeds so that differences can be judged against the spread.

Metrics (:func:`seat_toolkit.analysis.metrics.plant_metrics`, names as there): seat a_w (ISO 2631-1 Wk), the
unweighted RMS of the paper's Eq. 17, cab-floor a_w, SEAT factor, the 0.5-4 Hz seat-PSD peak (Welch 0.1 Hz), max
|seat deflection|; and, of this study: reduction of a_w vs ``ps`` of the same variation, drum hop % (share of 1 kHz samples with zero drum contact force), C_semi statistics, and the Wk-weighted
band RMS of seat and floor (from the PSD of ``seat_toolkit.analysis.iso2631.weighted``).

Outputs in DIR (default ``out/sensitivity``), built in a temporary sibling folder and renamed into place
only when complete (an existing DIR is never left half-written): ``sensitivity.json`` (every run),
``sensitivity.md`` (tables), ``*.png`` (matplotlib, Agg).  Bad arguments: one line on stderr, exit 2.
The plant is ``--plant``, else :func:`seat_toolkit.experiment.paths.plant_path`.

The runs go through the sweep's runner (:func:`seat_toolkit.experiment.sweep.run_batch`: ``--workers N``
threads, or Dask with ``--scheduler``; the plant's ``.npy`` record, analysed by :func:`analyse`), journalled in
``DIR.work/runs.jsonl`` (a run with an ``ok`` row is not run again when an interrupted study is started
again; the folder is removed when the study is complete). The variation set: :mod:`seat_toolkit.experiment.
sensitivity_set`; the tables and plots: :mod:`seat_toolkit.experiment.sensitivity_report`.
"""
from __future__ import annotations

import functools
import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.experiment import cli_options, paths
from seat_toolkit.experiment.sensitivity_set import (COMPONENT_SETS, COMPONENTS, paper_values,  # noqa: F401
                                                     variation_set, variations)

BANDS_HZ = (0.5, 2.0, 4.0, 6.0, 10.0, 20.0, 40.0, 80.0)


# ---------------------------------------------------------------------------------------------- one run
def analyse(csv: Path, drum_hz: float) -> dict:
    """Metrics of one plant record (CSV or ``.npy``): :func:`seat_toolkit.analysis.metrics.plant_metrics` and this study's extras."""
    import numpy as np

    from seat_toolkit import logs
    from seat_toolkit.analysis import iso2631, metrics, spectral

    d = logs.read_plant_csv(csv)
    fs = d.fs_hz
    a, fl = d["seat_acc_mps2"], d["cab_floor_acc_mps2"]
    dur = len(a) / fs
    res = max(0.1, 1.0 / dur)                       # a record must hold one Welch segment
    m = metrics.plant_metrics(d, fs_hz=fs, psd_resolution_hz=res)
    out = {k: m[k] for k in ("a_w_mps2", "rms_mps2", "floor_a_w_mps2", "psd_peak_hz", "psd_peak_m2ps3")}
    out.update(psd_resolution_hz=res, defl_max_abs_m=m["defl_max_abs_m"],
               defl_rms_m=float(np.std(d["seat_defl_m"])),
               hop_pct=float(100.0 * np.mean(d["drum_contact_force_N"] <= 0.0)))
    out["seat_factor"] = m["seat_factor"] if out["floor_a_w_mps2"] > 0 else None
    f, pxx = spectral.psd(a, fs, res)
    c = d["c_semi_Nspm"]
    if np.any(c > 0):
        out["c_semi_Nspm"] = {"mean": float(np.mean(c)), "p10": float(np.percentile(c, 10)),
                              "p50": float(np.percentile(c, 50)), "p90": float(np.percentile(c, 90)),
                              "share_ge_1200_pct": float(100.0 * np.mean(c >= 1200.0))}
    # Wk-weighted band RMS (m/s^2) from the PSD of the weighted signal: sum over bands ~ a_w^2
    for key, sig in (("seat", a), ("floor", fl)):
        fw, pw = spectral.psd(iso2631.weighted(sig, fs), fs, res)
        bands = {}
        for lo, hi in zip(BANDS_HZ[:-1], BANDS_HZ[1:]):
            m = (fw >= lo) & (fw < hi)
            bands[f"{lo:g}-{hi:g}"] = float(math.sqrt(np.sum(pw[m]) * (fw[1] - fw[0])))
        out[f"{key}_band_wk_mps2"] = bands
    # floor PSD at the drum frequency vs the median of its neighbourhood (the exciter line)
    ff, pf = spectral.psd(fl, fs, res)
    i = int(np.argmin(np.abs(ff - drum_hz)))
    near = (np.abs(ff - drum_hz) > 2.0) & (np.abs(ff - drum_hz) < 8.0)
    out["floor_psd_at_drum_m2ps3"] = float(np.max(pf[max(0, i - 1):i + 2]))
    out["floor_line_ratio"] = float(out["floor_psd_at_drum_m2ps3"] / max(np.median(pf[near]), 1e-300))
    keep = (f >= 0.3) & (f <= 40.0)
    out["_psd"] = {"f_hz": f[keep].round(4).tolist(), "seat": pxx[keep].tolist(),
                   "floor": np.interp(f[keep], ff, pf).tolist()}
    return out


# ---------------------------------------------------------------------------------------------- the runs
class ArgError(Exception):
    pass


def find_plant(args) -> Path:
    """The plant binary of the arguments (:func:`cli_options.plant_of`), checked."""
    problem = cli_options.shared_problem(args)
    if problem:
        raise ArgError(problem)
    return Path(cli_options.plant_of(args))


def build_tasks(vs: list[dict], args) -> list[dict]:
    """The study's runs: each variation's seats x controllers x components at ``--seed``, and the paper
    point's full runs on ``--seeds`` seeds; each task ``{variation, seat, controller, component, seed, sets}``."""
    tasks = []
    comps = ("full",) if args.no_decompose else COMPONENTS

    def add(v, seat, ctrl, comp, seed):
        tasks.append({"variation": v["name"], "seat": seat, "controller": ctrl, "component": comp, "seed": seed,
                      "sets": v["sets"] + COMPONENT_SETS[comp]})

    for v in vs:
        for seat in v["seats"]:
            ctrls = ["none"] if seat.startswith("ps") else (["float", "firmware"] if v["firmware"] else ["float"])
            for ctrl in ctrls:
                for comp in comps:
                    add(v, seat, ctrl, comp, args.seed)
                if v["name"] == "paper":
                    for k in range(1, args.seeds):
                        add(v, seat, ctrl, "full", args.seed + k)
    return tasks


def run_of(task: dict, duration_s: float):
    """The sweep :class:`~seat_toolkit.experiment.spec.Run` of a task (its ``--set`` overrides one value per key:
    no variation sets a key twice, a test checks it)."""
    from seat_toolkit.experiment.spec import make_run

    params = {"seat": task["seat"], "duration": float(duration_s), "seed": int(task["seed"])}
    if task["controller"] != "none":
        params["controller"] = task["controller"]
    return make_run(params, dict(s.split("=", 1) for s in task["sets"]))


#: the runner's columns that are not this study's (its row holds the task, the plant version and the figures)
RUNNER_KEYS = frozenset({"id", "label", "status", "error", "wall_s", "exit_code", "plant_version", "csv",
                         "c_s_Nspm", "end_stop_m", "defl_limit_m", "end_stop_impacts", "end_stop_peak_force_N",
                         "duration", "controller", "seat", "seed"})


def study_row(task: dict, r: dict) -> dict:
    """The study's row of a task from the runner's row ``r``: status ``ok``, ``diverged`` (plant exit 3),
    ``exit_<N>`` or ``analysis_error``, the plant's wall time and version, the figures of :func:`analyse`."""
    row = {k: task[k] for k in ("variation", "seat", "controller", "component", "seed", "sets")}
    row["plant_wall_s"] = r.get("wall_s")
    rc, err = r.get("exit_code"), str(r.get("error", ""))
    if r.get("status") == "ok":
        row["status"] = "ok"
        row["plant_version"] = r.get("plant_version")
        row.update({k: v for k, v in r.items() if k not in RUNNER_KEYS and not k.startswith("set.")})
        return row
    if rc == 0:
        row["status"], row["error"] = "analysis_error", err.removeprefix("metrics: ")
        return row
    # the plant's last stderr line (the runner keeps the last lines, joined by " | ")
    msg = re.sub(r"^exit -?\d+ \([^)]*\): ", "", err.split("; a sweep spec's keep_csv", 1)[0]).split(" | ")[-1]
    row["status"], row["error"] = ("diverged" if rc == 3 else f"exit_{rc}"), msg
    return row


def run_study(tasks: list[dict], args, plant: Path, journal: Path) -> list[dict]:
    """Every task through the sweep's runner (:func:`seat_toolkit.experiment.sweep.run_batch` on ``--workers``
    threads or ``--scheduler``), journalled in ``journal``; the study's rows in task order."""
    from tqdm import tqdm

    from seat_toolkit.experiment.sweep import dask_client, run_batch

    salt = paths.file_sha256(plant)
    runs = [run_of(t, args.duration) for t in tasks]
    items = [(r, r.run_id(salt)) for r in runs]
    analyse_run = functools.partial(analyse, drum_hz=paper_values()["exciter.freq_Hz"])
    bar = tqdm(total=len(items), desc="sensitivity", unit="run", disable=not sys.stderr.isatty(), file=sys.stderr,
               dynamic_ncols=True)
    with dask_client(args.scheduler, args.workers) as client:
        res = run_batch(client, items, journal, str(plant), bar=bar, desc="sensitivity", analyse=analyse_run)
    bar.close()
    return [study_row(t, res[i]) for t, (_, i) in zip(tasks, items)]


# ---------------------------------------------------------------------------------------------- main
def parse(argv):
    ap = cli_options.Parser(prog="plant_sim/run_sensitivity",
                            description="One-at-a-time sensitivity study of roller_plant about the paper point.")
    ap.add_argument("--set-name", default="full", choices=("full", "modest", "quick"),
                    help="variation set: full (all), modest (tools/experiment), quick (tests)")
    ap.add_argument("--quick", action="store_true", help="= --set-name quick --duration 2 --seeds 2 --no-plots")
    ap.add_argument("--only", default=None, help="keep only variations whose name matches this regex")
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds per run (default 60)")
    ap.add_argument("--seed", type=int, default=1, help="road seed of every variation (default 1)")
    ap.add_argument("--seeds", type=int, default=None, help="seeds at the paper point for the spread (default 5)")
    cli_options.add_shared(ap, out_default=str(paths.ROOT / "out" / "sensitivity"), workers_aliases=("--jobs",),
                           workers_default=2, progress=False)
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--no-decompose", action="store_true", help="full runs only (no road-only/exciter-only)")
    ap.add_argument("--list", action="store_true", help="print the variations and exit")

    def error(msg):
        raise ArgError(msg)
    ap.error = error                                  # one line, exit 2 (below)
    a = ap.parse_args(argv)
    if a.quick:
        a.set_name = "quick" if a.set_name == "full" else a.set_name
        a.duration = 2.0 if a.duration is None else a.duration
        a.seeds = 2 if a.seeds is None else a.seeds
        a.no_plots = True
    a.duration = 60.0 if a.duration is None else a.duration
    a.seeds = 5 if a.seeds is None else a.seeds
    if not (1.0 <= a.duration <= 3600.0):
        raise ArgError(f"--duration {a.duration:g}: allowed 1 ... 3600 s")
    if not (1 <= a.seeds <= 50):
        raise ArgError(f"--seeds {a.seeds}: allowed 1 ... 50")
    if not (1 <= a.workers <= 64):
        raise ArgError(f"--workers {a.workers}: allowed 1 ... 64")
    if a.seed < 0:
        raise ArgError(f"--seed {a.seed}: allowed >= 0")
    if a.only is not None:
        try:
            re.compile(a.only)
        except re.error as e:
            raise ArgError(f"--only {a.only!r}: not a regular expression ({e})") from None
    return a


def check_args(argv) -> tuple:
    """The checked arguments, the variations and the plant: (args, variations, plant, out); raises
    :class:`ArgError` (one line) for bad input."""
    args = parse(sys.argv[1:] if argv is None else argv)
    vs = variation_set(args.set_name)
    if args.only:
        vs = [v for v in vs if re.search(args.only, v["name"]) or v["name"] == "paper"]
    if args.list:
        return args, vs, None, None
    plant = find_plant(args)
    out = Path(args.out).resolve()
    if out.exists() and not out.is_dir():
        raise ArgError(f"--out {out}: exists and is not a folder")
    return args, vs, plant, out


def write_study(stage: Path, args, vs: list, rows: list, plant: Path, wall: float) -> list:
    """sensitivity.{md,json} and the plots into ``stage``; the plot files."""
    from seat_toolkit.experiment import sensitivity_report as rep

    rep.add_reductions(rows)
    version = next((r["plant_version"] for r in rows if r.get("plant_version")), "?")
    result = {"settings": {"set_name": args.set_name, "duration_s": args.duration, "seed": args.seed,
                           "seeds_at_paper_point": args.seeds, "jobs": args.workers, "plant": str(plant),
                           "plant_version": version, "decompose": not args.no_decompose,
                           "wall_s": round(wall, 1), "only": args.only},
              "variations": vs, "runs": rows}
    result["seed_spread"] = rep.seed_spread(rows)
    (stage / "sensitivity.md").write_text(rep.markdown(result))
    made = [] if args.no_plots else rep.plots(result, stage)
    result["plots"] = made
    slim = dict(result, runs=[{k: v for k, v in r.items() if k != "_psd"} for r in rows])
    (stage / "sensitivity.json").write_text(json.dumps(slim, indent=1))
    return made


def swap_into_place(stage: Path, out: Path) -> None:
    """Rename the finished folder ``stage`` to ``out`` (an existing ``out`` is replaced as a whole:
    :func:`seat_toolkit.files.replace_folder`)."""
    files.replace_folder(stage, out)


def main(argv=None) -> int:
    """``plant_sim/run_sensitivity``: check the arguments, run the study, write DIR. Returns the exit status:
    0 done, 1 a run failed otherwise than by divergence, 2 bad arguments, 130/143/129 stopped by
    SIGINT/SIGTERM/SIGHUP (:func:`seat_toolkit.experiment.sweep.run_stoppable`)."""
    from seat_toolkit.experiment.sweep import run_stoppable
    return run_stoppable("run_sensitivity", _main, argv)


def _main(argv) -> int:
    try:
        args, vs, plant, out = check_args(argv)
    except ArgError as e:
        print(f"run_sensitivity: {e}", file=sys.stderr)
        return 2
    if args.list:
        for v in vs:
            print(f"{v['name']:22s} {v['group']:13s} {v['label']}  [{' '.join(v['sets'])}]")
        return 0
    ver = subprocess.run([str(plant), "--help"], capture_output=True, text=True).returncode  # runs at all?
    if ver != 0:
        print(f"run_sensitivity: {plant} --help failed (exit {ver})", file=sys.stderr)
        return 2
    out.parent.mkdir(parents=True, exist_ok=True)
    work = out.with_name(out.name + ".work")          # the journal: an interrupted study resumes from it
    work.mkdir(exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        tasks = build_tasks(vs, args)
        t0 = time.monotonic()
        print(f"run_sensitivity: {len(vs)} variations, {len(tasks)} runs of {args.duration:g} s, "
              f"{args.workers} jobs -> {out}", file=sys.stderr)
        rows = run_study(tasks, args, plant, work / "runs.jsonl")
        wall = time.monotonic() - t0
        made = write_study(stage, args, vs, rows, plant, wall)
        swap_into_place(stage, out)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    shutil.rmtree(work, ignore_errors=True)
    bad = [r for r in rows if r["status"] != "ok"]
    print(f"run_sensitivity: {len(rows)} runs in {wall:.0f} s ({len(bad)} not ok: "
          f"{', '.join(sorted({r['status'] for r in bad})) or 'none'}); wrote {out}/sensitivity.{{json,md}}"
          + (f" and {len(made)} plots" if made else ""), file=sys.stderr)
    # a diverged run (exit 3) is a result; any other failure means a variation no longer fits the plant
    broken = [r for r in bad if r["status"] != "diverged"]
    for r in broken[:5]:
        print(f"run_sensitivity: {r['variation']} {r['seat']} {r['component']}: {r['status']}: {r.get('error', '')}",
              file=sys.stderr)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
