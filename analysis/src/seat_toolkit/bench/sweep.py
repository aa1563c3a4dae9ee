"""``tools/bench sweep [REPEATS] [--workers N]``: the sweep machinery against the plant alone.

Benchmark of the sweep machinery: the plant's own throughput against the same runs through
tools/sweep and through the optimiser's evaluation, side by side in one run on the same machine.
  (a) bare: the exact roller_plant command lines the sweep executes (same outputs, same worker count, a pool
      of N processes at a time, no Python work per run) -- the baseline;
  (b) `tools/sweep analysis/src/seat_toolkit/experiment/specs/fig10_mass.toml --workers N` end to end
      (interpreter start, imports, every run, metrics, journal, results.csv/.parquet), each
      time into a fresh folder; and the same grid on road seeds 1-3 (108 runs): the difference of the two
      (72 runs) is the sweep's throughput without its fixed start-up cost (`marginal`);
  (b') the same 108 runs through tools/sweep's main() in an interpreter that has already imported what a
      sweep loads, timed from the call to its return inside that process (`after its imports`): the sweep
      without its fixed start-up cost, measured in one run (the marginal, a difference of two end-to-end
      sweeps, carries the start-up's own spread of +-0.3 s CPU and is printed beside it);
  (b'') `tools/sweep fig10_mass.toml` end to end as (b) but with the run's metrics replaced by a function that
      returns zeros at no cost (`metrics free`): the bound of (b) with the metrics of the analysis package
      infinitely fast -- interpreter start, the sweep's own imports, pyarrow for results.parquet, the runner,
      journal and tables; its table is not a result and is not compared;
  (c) the optimiser's evaluation: one generation of a small GA spec (16 candidates x 2 scenarios of 60 s,
      the pymoo initial population of `tools/optimize`) through its evaluation batch (`run_batch` on an open
      local pool, as in every generation), against the same plant commands bare.
The cases are interleaved, REPEATS times (default 3), so that all see the same load; medians are reported.
efficiency = bare / tool, in CPU time (the process tree of each case, user + system; the optimiser
evaluation's includes the pool threads of this process) and in wall time; the goal is >= 0.80.
The primary line is the throughput without the fixed start-up cost: the 108-run sweep after its imports (b')
and the optimiser's evaluation (a batch on an already open pool: no interpreter start or import);
beside it the end-to-end ratios and the fixed start-up cost of tools/sweep (its 36-run CPU minus 36 times
its marginal per-run CPU).
Prints a table and writes out/bench/sweep.json.
  tools/bench sweep [REPEATS] [--workers N]
  SEAT_BENCH_BUILD_DIR=build/h-perf tools/bench sweep   # a private release tree (configured by you)
"""
from __future__ import annotations

import csv
import hashlib
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from seat_toolkit.cli_parser import Parser
from seat_toolkit.experiment.paths import ROOT

SPECS = ROOT / "analysis" / "src" / "seat_toolkit" / "experiment" / "specs"
SWEEP_SPEC = SPECS / "fig10_mass.toml"
GA_SPEC = """
[optimize]
seed = 3
generations = 1
population = 16
seat = "sas_qzss"
duration = 60
travel_limit_m = 0.10
[[scenario]]
driver_mass = 60
[[scenario]]
driver_mass = 100
"""
SWEEP3_SPEC = """
[fixed]
duration = 60
controller = "firmware"
[vary]
seat = ["ps", "sas", "ps_qzss", "sas_qzss"]
driver_mass = { start = 60, stop = 100, step = 5 }
seed = [1, 2, 3]
"""
CASES = ("bare_sweep", "sweep", "sweep_free", "bare_sweep3", "sweep3", "sweep3_warm", "bare_ga", "ga_eval")
NAMES = {"bare_sweep": f"bare plant, {SWEEP_SPEC.name} commands", "sweep": "tools/sweep end to end",
         "sweep_free": "tools/sweep end to end, metrics free (bound)",
         "bare_sweep3": "bare plant, the same on seeds 1-3", "sweep3": "tools/sweep end to end, seeds 1-3",
         "sweep3_warm": "tools/sweep main() after its imports, seeds 1-3",
         "bare_ga": "bare plant, GA generation commands", "ga_eval": "optimiser evaluation (run_batch)"}


@dataclass
class Bench:
    """What every case needs: the plant (absolute path), the worker count, the scratch folder."""

    plant: str
    workers: int
    scratch: Path


def own_cpu_s() -> float:
    """CPU seconds (user + system) of this thread and of the reaped children: what a bare pool or a
    tools/sweep subprocess costs, without the GA client's idle threads in this process."""
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.thread_time() + ch.ru_utime + ch.ru_stime


def tree_cpu_s() -> float:
    """CPU seconds (user + system) of this process, its reaped children and every live descendant."""
    import psutil

    me = resource.getrusage(resource.RUSAGE_SELF)
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    total = me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime
    for p in psutil.Process().children(recursive=True):
        try:
            t = p.cpu_times()
            total += t.user + t.system + t.children_user + t.children_system
        except psutil.Error:
            pass
    return total


def bare(b: Bench, runs, tag) -> tuple:
    """Run the plant commands the runner would run, N at a time; (wall s, CPU s)."""
    from seat_toolkit.experiment import runner

    base = b.scratch / f"bare-{tag}"
    cmds = []
    for k, r in enumerate(runs):
        d = base / f"{k:04d}"
        d.mkdir(parents=True)
        cmds.append(runner.plant_command(r, b.plant, str(d / runner.RECORD_NAME)))
    c0, t0 = own_cpu_s(), time.perf_counter()
    todo, live = list(reversed(cmds)), {}
    while todo or live:
        while todo and len(live) < b.workers:
            cmd = todo.pop()
            p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            live[p.pid] = (p, cmd)
        pid, status = os.wait()
        p, cmd = live.pop(pid)
        p.returncode = os.waitstatus_to_exitcode(status)
        if p.returncode != 0:
            sys.exit(f"bench sweep: {' '.join(cmd)} failed (exit {p.returncode}): {p.stderr.read().decode()}")
        p.stderr.close()
    wall, cpu = time.perf_counter() - t0, own_cpu_s() - c0
    shutil.rmtree(base)
    return wall, cpu


def tool_sweep(b: Bench, tag, spec_path) -> tuple:
    """`tools/sweep SPEC --workers N` end to end into a fresh folder; (wall s, CPU s, rows)."""
    out = b.scratch / f"sweep-{tag}"
    cmd = [str(ROOT / "tools" / "sweep"), str(spec_path), "--workers", str(b.workers), "--plant", b.plant,
           "-o", str(out), "--no-progress"]
    c0, t0 = own_cpu_s(), time.perf_counter()
    p = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, own_cpu_s() - c0
    if p.returncode != 0:
        sys.exit(f"bench sweep: {' '.join(cmd)} failed (exit {p.returncode}): {p.stderr}")
    with open(out / "results.csv", newline="") as f:  # the table without the timing column
        rows = json.dumps([{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)])
    shutil.rmtree(out)
    return wall, cpu, rows


WARM_SWEEP = r"""
import json, resource, sys, time
import numpy, pandas, pyarrow, pyarrow.parquet, scipy.signal, tqdm  # noqa: F401
from seat_toolkit.analysis import metrics, summary  # noqa: F401
from seat_toolkit.experiment import sweep
def cpu():
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime
c0, t0 = cpu(), time.perf_counter()
rc = sweep.main(sys.argv[1:])
print(json.dumps({"rc": rc, "wall": time.perf_counter() - t0, "cpu": cpu() - c0}))
"""


#: tools/sweep (``python -m seat_toolkit.experiment.sweep``) with the run's metrics at no cost: every metric 0.0
#: (the end-stop figures still come from the plant's meta data) and their imports not prefetched; the bound of
#: the end-to-end case.
FREE_METRICS_SWEEP = r"""
import sys
from seat_toolkit.analysis import metrics
metrics.metrics_from_csv = lambda path, skip_s=0.0: dict.fromkeys(
    [k for k in metrics.METRICS if not k.startswith("end_stop_")], 0.0)
from seat_toolkit.experiment import sweep
prefetch = sweep.prefetch_imports
sweep.prefetch_imports = lambda metrics=True: prefetch(metrics=False)   # nor their imports (scipy.signal)
sys.exit(sweep.main(sys.argv[1:]))
"""


def free_metrics_sweep(b: Bench, tag, spec_path) -> tuple:
    """FREE_METRICS_SWEEP end to end into a fresh folder (a fresh interpreter, as tools/sweep); (wall s, CPU s)."""
    out = b.scratch / f"free-{tag}"
    cmd = [sys.executable, "-c", FREE_METRICS_SWEEP, str(spec_path), "--workers", str(b.workers), "--plant",
           b.plant, "-o", str(out), "--no-progress"]
    c0, t0 = own_cpu_s(), time.perf_counter()
    p = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, own_cpu_s() - c0
    if p.returncode != 0:
        sys.exit(f"bench sweep: the metrics-free sweep failed (exit {p.returncode}): {p.stderr}")
    shutil.rmtree(out)
    return wall, cpu


def warm_sweep(b: Bench, tag, spec_path) -> tuple:
    """tools/sweep's main() after the imports (WARM_SWEEP) into a fresh folder; (wall s, CPU s)."""
    out = b.scratch / f"warm-{tag}"
    p = subprocess.run([sys.executable, "-c", WARM_SWEEP, str(spec_path), "--workers", str(b.workers),
                        "--plant", b.plant, "-o", str(out), "--no-progress"],
                       stdin=subprocess.DEVNULL, capture_output=True, text=True)
    try:
        r = json.loads(p.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        sys.exit(f"bench sweep: the warm sweep failed (exit {p.returncode}): {p.stderr}")
    if r["rc"] != 0:
        sys.exit(f"bench sweep: the warm sweep returned {r['rc']}: {p.stderr}")
    shutil.rmtree(out)
    return r["wall"], r["cpu"]


def ga_eval(b: Bench, client, items, tag) -> tuple:
    """One generation through the optimiser's evaluation batch on a running client; (wall s, CPU s)."""
    from seat_toolkit.experiment import sweep as sweep_mod

    out = b.scratch / f"ga-{tag}"
    out.mkdir()
    c0, t0 = tree_cpu_s(), time.perf_counter()
    res = sweep_mod.run_batch(client, items, out / "evals.jsonl", b.plant)
    wall, cpu = time.perf_counter() - t0, tree_cpu_s() - c0
    bad = [r for r in res.values() if r.get("status") != "ok"]
    if bad:
        sys.exit(f"bench sweep: GA evaluation failed: {bad[0].get('error')}")
    shutil.rmtree(out)
    return wall, cpu


def import_cost(module) -> tuple:
    """(wall s, CPU s) of a fresh interpreter importing `module` (the sweep's fixed start-up costs)."""
    c0, t0 = own_cpu_s(), time.perf_counter()
    subprocess.run([sys.executable, "-c", f"import {module}"], check=True)
    return time.perf_counter() - t0, own_cpu_s() - c0


def workload(b: Bench) -> dict:
    """The runs of every case: the sweep spec's, the same on seeds 1-3 (spec file in the scratch folder) and
    the GA's first generation (tools/optimize's seeded initial population) as (Run, id) items."""
    from seat_toolkit.experiment import optimize as opt_mod, spec as spec_mod

    (b.scratch / "fig10_mass_seeds.toml").write_text(SWEEP3_SPEC)
    (b.scratch / "ga.toml").write_text(GA_SPEC)
    cfg = opt_mod.load_opt_spec(b.scratch / "ga.toml")
    salt = hashlib.sha256(Path(b.plant).read_bytes()).hexdigest()
    items = opt_mod.generation_items(cfg, opt_mod.initial_population(cfg), salt)
    return {"sweep_runs": spec_mod.load_spec(SWEEP_SPEC).runs,
            "sweep3_runs": spec_mod.load_spec(b.scratch / "fig10_mass_seeds.toml").runs,
            "items": items, "ga_runs": [r for r, _ in items]}


def one_case(b: Bench, w: dict, client, case: str, k: int, tables: set) -> tuple:
    """Measure one case of repeat ``k``: (wall s, CPU s)."""
    if case == "bare_sweep":
        return bare(b, w["sweep_runs"], f"s{k}")
    if case == "sweep":
        wall, cpu, tab = tool_sweep(b, k, SWEEP_SPEC)
        tables.add(tab)
        return wall, cpu
    if case == "sweep_free":
        return free_metrics_sweep(b, k, SWEEP_SPEC)
    if case == "bare_sweep3":
        return bare(b, w["sweep3_runs"], f"t{k}")
    if case == "sweep3":
        return tool_sweep(b, f"3-{k}", b.scratch / "fig10_mass_seeds.toml")[:2]
    if case == "sweep3_warm":
        return warm_sweep(b, k, b.scratch / "fig10_mass_seeds.toml")
    if case == "bare_ga":
        return bare(b, w["ga_runs"], f"g{k}")
    return ga_eval(b, client, w["items"], k)


def measure(b: Bench, w: dict, repeats: int) -> tuple:
    """Every case ``repeats`` times, interleaved (the order reversed every other repeat):
    (measurements {case: {"wall": [...], "cpu": [...]}}, local pool start s, identical tables?)."""
    from seat_toolkit.experiment import sweep as sweep_mod

    meas = {k: {"wall": [], "cpu": []} for k in CASES}
    tables = set()
    t0 = time.perf_counter()
    with sweep_mod.dask_client(workers=b.workers) as client:
        cluster_start_s = time.perf_counter() - t0
        ga_eval(b, client, w["items"][:b.workers], "warm")  # workers import the toolkit once (as after a generation)
        for k in range(repeats):
            order = [("bare_sweep", "sweep", "sweep_free"), ("bare_sweep3", "sweep3", "sweep3_warm"),
                     ("bare_ga", "ga_eval")]
            if k % 2:
                order = [tuple(reversed(o)) for o in order]
            for pair in order:
                for case in pair:
                    wall, cpu = one_case(b, w, client, case, k, tables)
                    meas[case]["wall"].append(wall)
                    meas[case]["cpu"].append(cpu)
    return meas, cluster_start_s, len(tables) == 1


def figures(meas: dict, w: dict) -> dict:
    """Medians, efficiencies (bare / tool), per-run costs and the fixed start-up of tools/sweep."""
    med = {k: {m: statistics.median(v[m]) for m in ("wall", "cpu")} for k, v in meas.items()}
    n36, n108 = len(w["sweep_runs"]), len(w["sweep3_runs"])
    n_marg = n108 - n36

    def diff(case_a, case_b, m):
        """Median per-repeat difference of two cases, s."""
        return statistics.median([y - x for x, y in zip(meas[case_a][m], meas[case_b][m])])

    eff = {"sweep": {m: med["bare_sweep"][m] / med["sweep"][m] for m in ("wall", "cpu")},
           "sweep_free": {m: med["bare_sweep"][m] / med["sweep_free"][m] for m in ("wall", "cpu")},
           "sweep_108": {m: med["bare_sweep3"][m] / med["sweep3"][m] for m in ("wall", "cpu")},
           # the extra runs of the 108-run sweep over the 36-run one (the fixed start-up cost cancels)
           "sweep_marginal": {m: diff("bare_sweep", "bare_sweep3", m) / diff("sweep", "sweep3", m)
                              for m in ("wall", "cpu")},
           "sweep_warm": {m: med["bare_sweep3"][m] / med["sweep3_warm"][m] for m in ("wall", "cpu")},
           "ga_eval": {m: med["bare_ga"][m] / med["ga_eval"][m] for m in ("wall", "cpu")}}
    tool_run = {m: diff("sweep", "sweep3", m) / n_marg for m in ("wall", "cpu")}
    bare_run = {m: diff("bare_sweep", "bare_sweep3", m) / n_marg for m in ("wall", "cpu")}
    return {"med": med, "eff": eff, "tool_run": tool_run, "bare_run": bare_run,
            "fixed": {m: med["sweep"][m] - n36 * tool_run[m] for m in ("wall", "cpu")},
            "ga_run_cpu": {k: med[k]["cpu"] / len(w["ga_runs"]) for k in ("bare_ga", "ga_eval")},
            "primary_ok": eff["sweep_warm"]["cpu"] >= 0.80 and eff["ga_eval"]["cpu"] >= 0.80}


def print_table(b: Bench, w: dict, meas: dict, f: dict, repeats: int, extra: dict) -> None:
    """The benchmark's table on stdout."""
    med, eff = f["med"], f["eff"]
    n36, n108, nga = len(w["sweep_runs"]), len(w["sweep3_runs"]), len(w["ga_runs"])
    print(f"sweep benchmark: {n36} runs of {SWEEP_SPEC.name} and one GA generation ({nga} runs), {b.workers} "
          f"workers, {repeats} interleaved repeats, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}; "
          f"plant {b.plant}")
    print(f"{'case':44} {'runs':>5} {'wall s':>8} {'cpu s':>8}   (medians; every repeat: wall s)")
    for k in meas:
        n = {"bare_sweep": n36, "sweep": n36, "sweep_free": n36, "bare_sweep3": n108, "sweep3": n108,
             "sweep3_warm": n108}.get(k, nga)
        print(f"{NAMES[k]:44} {n:5d} {med[k]['wall']:8.3f} {med[k]['cpu']:8.3f}   "
              + " ".join(f"{x:.2f}" for x in meas[k]["wall"]))
    print(f"local pool start ({b.workers} workers, once for the GA evaluation): {extra['cluster_start_s']:.3f} s")
    print("fixed start-up costs, a fresh interpreter importing: "
          + ", ".join(f"{m} {x:.2f} s wall / {c:.2f} s CPU" for m, (x, c) in extra["imports"].items()))
    print(f"tools/sweep tables identical across repeats: {extra['identical']}  "
          "(distributed: imported only with --scheduler)")
    for k, what in (("sweep", f"tools/sweep {SWEEP_SPEC.name} ({n36} runs, end to end)"),
                    ("sweep_free", f"tools/sweep {SWEEP_SPEC.name} ({n36} runs, end to end), metrics free: the bound"),
                    ("sweep_108", f"tools/sweep seeds 1-3 ({n108} runs, end to end)"),
                    ("sweep_marginal", f"tools/sweep marginal ({n108 - n36} runs, start-up cancels)"),
                    ("sweep_warm", f"tools/sweep seeds 1-3 ({n108} runs) after its imports"),
                    ("ga_eval", "optimiser evaluation (one generation)")):
        e = eff[k]
        print(f"efficiency {what}: wall {e['wall']:.2f}, cpu {e['cpu']:.2f}  (goal >= 0.80 -> "
              f"{'met' if e['cpu'] >= 0.80 else 'NOT met'} in CPU)")
    free = eff["sweep_free"]["cpu"]
    print(f"bound of the end-to-end {n36}-run goal: with metrics that cost nothing tools/sweep reaches {free:.2f} CPU "
          f"-> the goal >= 0.80 end to end is {'within' if free >= 0.80 else 'out of'} reach of any metrics "
          f"implementation in the sweep (the rest is start-up, runner, journal and tables: "
          f"{med['sweep_free']['cpu'] - med['bare_sweep']['cpu']:.2f} s CPU over the bare plant)")
    print(f"per run (start-up cancelled): bare plant {f['bare_run']['cpu'] * 1e3:.1f} ms CPU, tools/sweep "
          f"{f['tool_run']['cpu'] * 1e3:.1f} ms CPU; GA batch: bare {f['ga_run_cpu']['bare_ga'] * 1e3:.1f} ms, "
          f"optimiser evaluation {f['ga_run_cpu']['ga_eval'] * 1e3:.1f} ms CPU")
    print(f"efficiency (primary, without the fixed start-up; cpu, wall in brackets): tools/sweep after its imports "
          f"{eff['sweep_warm']['cpu']:.2f} ({eff['sweep_warm']['wall']:.2f}), optimiser evaluation "
          f"{eff['ga_eval']['cpu']:.2f} ({eff['ga_eval']['wall']:.2f}) -> goal >= 0.80 "
          f"{'met' if f['primary_ok'] else 'NOT met'}; marginal {eff['sweep_marginal']['cpu']:.2f} (a difference "
          f"of two end-to-end sweeps: noisy); end to end {eff['sweep']['cpu']:.2f} ({n36} runs), "
          f"{eff['sweep_108']['cpu']:.2f} ({n108} runs); fixed start-up of tools/sweep {f['fixed']['cpu']:.2f} s "
          f"CPU, {f['fixed']['wall']:.2f} s wall")


def write_json(b: Bench, w: dict, meas: dict, f: dict, repeats: int, extra: dict) -> None:
    """out/bench/sweep.json."""
    eff = f["eff"]
    doc = {"benchmark": "sweep", "workers": b.workers, "repeats": repeats, "plant": b.plant,
           "load_avg_1min": os.getloadavg()[0], "spec": str(SWEEP_SPEC.relative_to(ROOT)), "ga_spec": GA_SPEC,
           "runs": {"sweep": len(w["sweep_runs"]), "sweep_seeds_1_3": len(w["sweep3_runs"]), "ga": len(w["ga_runs"])},
           "cluster_start_s": extra["cluster_start_s"],
           "import_cost_s": {m: {"wall": x, "cpu": c} for m, (x, c) in extra["imports"].items()},
           "measurements": meas, "medians": f["med"], "efficiency": eff, "goal": 0.80,
           "primary": {"sweep_warm_cpu": eff["sweep_warm"]["cpu"], "ga_eval_cpu": eff["ga_eval"]["cpu"],
                       "met": f["primary_ok"]},
           "per_run_s": {"bare": f["bare_run"], "sweep": f["tool_run"], "ga_bare_cpu": f["ga_run_cpu"]["bare_ga"],
                         "ga_eval_cpu": f["ga_run_cpu"]["ga_eval"]},
           "sweep_fixed_startup_s": f["fixed"],
           "sweep_tables_identical": extra["identical"]}
    (ROOT / "out" / "bench").mkdir(parents=True, exist_ok=True)
    with open(ROOT / "out" / "bench" / "sweep.json", "w") as fh:
        json.dump(doc, fh, indent=2)
    print("wrote out/bench/sweep.json")


def build_plant() -> str:
    """Build roller_plant in the release tree (``$SEAT_BENCH_BUILD_DIR``, default build/release); its path."""
    build = os.environ.get("SEAT_BENCH_BUILD_DIR", "build/release")
    cmds = ([["cmake", "--preset", "release"], ["cmake", "--build", "--preset", "release", "-j", "2",
                                                "--target", "roller_plant"]] if build == "build/release"
            else [["cmake", "--build", build, "-j", "2", "--target", "roller_plant"]])
    for cmd in cmds:
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    return str((ROOT / build / "bin" / "roller_plant").resolve())


def main(argv=None) -> int:
    """``tools/bench sweep``: build the plant, measure every case, print the table, write out/bench/sweep.json."""
    ap = Parser(prog="tools/bench sweep", description=__doc__.split("\n\n")[0])
    ap.add_argument("repeats", nargs="?", type=int, default=3, help="interleaved repetitions (median reported)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2, help="worker count of every case")
    args = ap.parse_args(argv)
    b = Bench(plant=build_plant(), workers=args.workers, scratch=Path(tempfile.mkdtemp(prefix="seat-bench-sweep-")))
    try:
        w = workload(b)
        imports = {m: import_cost(m) for m in ("numpy", "scipy.signal", "distributed", "pyarrow.parquet")}
        meas, cluster_start_s, identical = measure(b, w, args.repeats)
    finally:
        shutil.rmtree(b.scratch, ignore_errors=True)
    f = figures(meas, w)
    extra = {"cluster_start_s": cluster_start_s, "imports": imports, "identical": identical}
    print_table(b, w, meas, f, args.repeats, extra)
    write_json(b, w, meas, f, args.repeats, extra)
    return 0


if __name__ == "__main__":
    sys.exit(main())
