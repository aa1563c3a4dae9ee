"""``tools/optimize SPEC.toml -o DIR``: NSGA-II tuning of the fuzzy controller (rules, input ranges, output centres).

Decision vector (:mod:`optimize_vars`): the 25 rule consequents (integers), optionally the scale of the e
and ec input ranges (``tune_input_ranges``) and the 3 inner output centres (``tune_out_centres``); the
output's end centres are the damper's range (``damper_min_Nspm`` .. ``damper_max_Nspm``, default the
template's RANGE). Objectives (``objectives``, minimised, each the mean over the spec's runs): ``a_w``
(ISO 2631-1 seat a_w, m/s^2) and/or ``vdv`` (m/s^1.75). Constraints: max |seat deflection| of every run
within ``travel_limit_m``; optionally the seat end-stop impacts summed over all runs at most
``max_end_stop_impacts`` and the largest VDV of a run at most ``vdv_limit_mps175``. A candidate that
``tools/fuzzygen`` rejects (the firmware's fixed-point formats cannot hold it) is infeasible and not simulated.
Candidates run the plant's idealised controller (``--controller float --set fuzzy.rules=...``
[``fuzzy.e_centres``, ``fuzzy.ec_centres``, ``fuzzy.out_centres``]); every (candidate, run) is one task of
the sweep's runner (a local pool, or a Dask cluster with ``--scheduler``).

Search (:mod:`optimize_ga`): pymoo's NSGA-II, seeded (candidate 0 = the template controller); every
evaluated controller is archived and the result is the archive's feasible Pareto front; the chosen
controller (``best.fcl``) is the front's lowest first objective. It stops when the hypervolume of the
front improves by less than ``convergence_tol_pct`` % over ``convergence_window`` generations, or after
``generations``. With ``holdout_seeds`` the template and the chosen controller are run again on those road
seeds (disjoint from ``seeds``) and both are reported.

Resumable: every run is journalled in ``DIR/evals.jsonl`` keyed by the run id; the search is seeded and
the plant deterministic, so a rerun (after an interruption, or with more generations) proposes the same
candidates and replays the finished runs from the journal.

Spec::

    [optimize]
    seed = 1
    generations = 60             # the most generations (the convergence rule usually stops it earlier)
    population = 24
    seat = "sas_qzss"            # semi-active seat the controller runs in (sas | sas_qzss)
    duration = 20                # s per scenario run (a scenario may override)
    objectives = ["a_w", "vdv"]  # default ["a_w"]
    travel_limit_m = 0.05        # max |seat deflection| allowed in every run, m
    max_end_stop_impacts = 0     # optional: seat end-stop impacts summed over all runs (meta.json end_stops)
    vdv_limit_mps175 = 2.0       # optional: the largest VDV of any run, m/s^1.75
    seeds = [101, 102]           # every scenario runs once per road seed (default: the plant's seed)
    holdout_seeds = [1, 2, 3]    # optional: evaluation seeds (disjoint from seeds)
    tune_out_centres = false     # also tune the 3 inner output centres
    tune_input_ranges = false    # also tune the scale of the e and ec term centres (x1/4 .. x4, int16 format)
    damper_min_Nspm = 100        # optional: the damper's range = the output's end centres
    damper_max_Nspm = 1500
    convergence_window = 10      # generations
    convergence_tol_pct = 0.5    # %
    fcl = "firmware/config/seat_fuzzy.fcl"   # the template controller (generation 1's first, and the result's text)
    seed_fcls = ["firmware/config/baseline_constant.fcl"]   # optional: more controllers put into generation 1

    [fixed]                      # plant parameters of every scenario (e.g. profile = "calibrated")
    profile = "calibrated"

    [[scenario]]                 # any plant parameter of a sweep spec except seat/controller/transport
    driver_mass = 60
    [[scenario]]
    speed = 3.0
    [scenario.set]
    "some.key" = 1.0

Outputs in DIR: ``best.fcl`` (the template with the chosen controller), ``tables/`` (``tools/fuzzygen`` of
``best.fcl``: firmware tables, .fis, .fll), ``report.md``, ``result.json``, ``history.csv`` and
``convergence.png`` (per generation: hypervolume, best objectives, wall time), ``front.csv`` (the Pareto
front), ``evals.jsonl`` (the journal).
"""
from __future__ import annotations

import contextlib
import subprocess
import sys
import time
from pathlib import Path

from seat_toolkit.experiment import cli_options, paths
from seat_toolkit.experiment import optimize_ga as oga
from seat_toolkit.experiment import optimize_vars as ov
from seat_toolkit.experiment.optimize_ga import PENALTY
from seat_toolkit.experiment.optimize_spec import (OBJECTIVES, SpecError, constraint_text, load_opt_spec,
                                                   n_constraints)
from seat_toolkit.experiment.spec import make_run
from seat_toolkit.experiment.sweep import dask_client, run_batch, run_stoppable
from seat_toolkit.fcl import variant as fcl

__all__ = ["PENALTY", "SpecError", "load_opt_spec", "constraint_text", "n_constraints", "score", "objective_values",
           "scenario_runs", "initial_population", "generation_items", "optimize", "main"]

#: the files written into the output folder (a baseline writes sweep.csv, not front.csv or convergence.png),
#: each through a temporary name and a rename (the tables/ are tools/fuzzygen's)
OUTPUTS = ("best.fcl", "front.csv", "convergence.png", "result.json", "report.md", "sweep.csv")


def initial_population(cfg: dict):
    """The seeded first generation (:func:`optimize_vars.initial_population`)."""
    return ov.initial_population(cfg)


def score(rows: list, limit_m: float, max_impacts: int | None = None, vdv_limit: float | None = None) -> tuple:
    """(mean a_w in m/s^2, constraint values g, feasible when every g <= 0) of one controller's scenario rows.

    g[0] = max |seat deflection| - ``limit_m`` (m); with ``max_impacts``, g[1] = (sum of the runs' seat
    end-stop impacts - ``max_impacts``) (count; a run without the end-stop count is infeasible); with
    ``vdv_limit``, the last g = largest VDV - ``vdv_limit`` (m/s^1.75). A failed run makes every g = PENALTY.
    """
    import numpy as np

    n = 1 + (max_impacts is not None) + (vdv_limit is not None)
    if any(r.get("status") != "ok" for r in rows):
        return PENALTY, [PENALTY] * n
    aw = float(np.mean([r["a_w_mps2"] for r in rows]))
    g = [float(max(r["defl_max_abs_m"] for r in rows)) - limit_m]
    if max_impacts is not None:
        if any("end_stop_impacts" not in r for r in rows):
            g.append(PENALTY)
        else:
            g.append(float(sum(int(r["end_stop_impacts"]) for r in rows) - max_impacts))
    if vdv_limit is not None:
        g.append(float(max(r["vdv_mps175"] for r in rows)) - vdv_limit)
    return aw, g


def objective_values(rows: list, objectives) -> list:
    """The objectives (:data:`optimize_spec.OBJECTIVES`, each the mean over ``rows``); PENALTY if a run failed."""
    if not rows or any(r.get("status") != "ok" for r in rows):
        return [PENALTY] * len(objectives)
    return [sum(float(r[OBJECTIVES[o][0]]) for r in rows) / len(rows) for o in objectives]


def scenario_runs(scenarios: list, c: dict) -> list:
    """The plant runs (one per scenario) that evaluate controller ``c`` (:func:`optimize_vars.decode`)."""
    return [make_run(sc["params"], {**sc["set"], **ov.plant_sets(c)}) for sc in scenarios]


def generation_items(cfg: dict, X, salt: str) -> list:
    """The ``(Run, id)`` items that evaluate the candidates ``X`` (one per candidate x scenario), in order
    (the bench times one generation's evaluation with it)."""
    enc = ov.encoding(cfg)
    return [(r, r.run_id(salt)) for x in X for r in scenario_runs(cfg["scenarios"], ov.decode(x, enc))]


def fuzzygen(fcl_path: Path, out_dir: Path) -> subprocess.CompletedProcess:
    """Run ``tools/fuzzygen FCL --out-dir DIR --export-dir DIR`` (firmware tables + .fis/.fll into DIR, not over the checked-in ones)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    cmd = [str(paths.fuzzygen_path()), str(fcl_path), "--out-dir", str(out_dir), "--export-dir", str(out_dir)]
    return subprocess.run(cmd, capture_output=True, text=True)


def plant_rows(cfg: dict, ctx: dict, cl, scenarios: list, ctrls: list) -> list:
    """One list of run rows per controller on ``scenarios``, via one batch of the runner on ``cl``."""
    items = []
    for c in ctrls:
        items += [(r, r.run_id(ctx["salt"])) for r in scenario_runs(scenarios, c)]
    res = run_batch(cl, items, ctx["journal"], ctx["plant"], desc="optimize")
    k = len(scenarios)
    return [[res[i] for _, i in items[j * k:(j + 1) * k]] for j in range(len(ctrls))]


def plant_evaluator(cfg: dict, ctx: dict, cl):
    """``evaluate([controller]) -> [(F, G)]`` on the plant; controllers the firmware cannot hold get PENALTY."""
    checked, n_g, n_f = {}, n_constraints(cfg), len(cfg["objectives"])

    def ok(c):
        key = tuple(tuple(c[k]) if c.get(k) else None for k in ("out", "e", "ec"))
        if key not in checked:
            checked[key] = ov.firmware_problem(ctx["enc"], c) is None
        return checked[key]

    def evaluate(ctrls):
        good = [ok(c) for c in ctrls]
        rows = plant_rows(cfg, ctx, cl, cfg["scenarios"], [c for c, g in zip(ctrls, good) if g])
        out = []
        for g in good:
            if not g:
                out.append(([PENALTY] * n_f, [PENALTY] * n_g))
                continue
            r = rows.pop(0)
            out.append((objective_values(r, cfg["objectives"]), score(r, *ctx["lims"])[1]))
        return out
    return evaluate


def eval_context(cfg: dict, out_dir, plant: str | None = None) -> dict:
    """What the plant evaluations of a search or a baseline sweep share: the output folder (created), the plant and
    its hash (the journal's salt), the journal, the spec's encoding and its constraint limits."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plant = str(plant or paths.plant_path())
    return {"out_dir": out_dir, "plant": plant, "salt": paths.file_sha256(plant), "journal": out_dir / "evals.jsonl",
            "enc": ov.encoding(cfg), "lims": (float(cfg["travel_limit_m"]), cfg.get("max_end_stop_impacts"),
                                              cfg.get("vdv_limit_mps175"))}


def client_or_local(client, scheduler: str | None, workers: int | None):
    """A context giving ``client`` as it is, or a Dask client of ``scheduler`` / ``workers`` local threads."""
    return contextlib.nullcontext(client) if client is not None else dask_client(scheduler, workers)


def optimize(cfg: dict, out_dir, client=None, workers: int | None = None, scheduler: str | None = None,
             plant: str | None = None, progress: bool = True) -> dict:
    """Run the search described by ``cfg`` (:func:`load_opt_spec`); write the outputs; return ``result.json``'s dict."""
    from seat_toolkit.experiment import optimize_report as rep

    ctx = eval_context(cfg, out_dir, plant)
    out_dir, enc = ctx["out_dir"], ctx["enc"]
    t0 = time.perf_counter()
    with client_or_local(client, scheduler, workers) as cl:
        search = oga.run_nsga(cfg, enc, plant_evaluator(cfg, ctx, cl), len(cfg["objectives"]), n_constraints(cfg),
                              progress, on_generation=lambda row: rep.append_history(out_dir, row))
        base, best = ov.baseline(enc), search["archive"].best()["c"]
        rows = {"before": None, "after": None, "holdout_before": None, "holdout_after": None}
        rows["before"], rows["after"] = plant_rows(cfg, ctx, cl, cfg["scenarios"], [base, best])
        if cfg["holdout_scenarios"]:
            rows["holdout_before"], rows["holdout_after"] = plant_rows(cfg, ctx, cl, cfg["holdout_scenarios"],
                                                                       [base, best])
    result = rep.write_results(cfg, ctx, search, base, best, rows)
    return {**result, "wall_s": time.perf_counter() - t0}  # not in result.json: it depends on the machine


def main(argv=None) -> int:
    """``tools/optimize``; a stop signal ends it cleanly (:func:`sweep.run_stoppable`: 130/143/129)."""
    return run_stoppable("tools/optimize", _main, argv)


def _main(argv) -> int:
    ap = cli_options.Parser(prog="tools/optimize", description=__doc__.split("\n\n")[0])
    ap.add_argument("spec", help="optimiser spec (TOML); format in analysis/src/seat_toolkit/experiment/optimize.py")
    ap.add_argument("--baseline", choices=("constant", "end_stop"), default=None,
                    help="instead of the search: the sweep that tunes a baseline table on the spec's runs "
                         "(seat_toolkit.experiment.baselines)")
    cli_options.add_shared(ap, out_help="output folder (best.fcl, tables/, report.md, history.csv)")

    def load(path):
        cfg = load_opt_spec(path)
        try:
            fcl.read_rules(Path(cfg["fcl"]).read_text())
            enc = ov.encoding(cfg)
        except (OSError, fcl.FclError) as e:
            raise SpecError(f"{cfg['fcl']}: {e}") from None
        for f in cfg["seed_fcls"]:
            try:
                ov.from_fcl(Path(f).read_text(), enc)
            except (OSError, fcl.FclError, ValueError) as e:
                raise SpecError(f"{f}: {e} (a seed_fcls controller)") from None
        return cfg

    a, cfg, status = cli_options.parse_checked(ap, argv, load, out_check=cli_options.files_problem(OUTPUTS))
    if status is not None:
        return status
    plant = cli_options.plant_of(a)
    if a.baseline:
        from seat_toolkit.experiment import baselines

        r = baselines.run(a.baseline, cfg, a.out, workers=a.workers, scheduler=a.scheduler, plant=plant)
        print(f"tools/optimize --baseline {a.baseline}: {r['summary']}; {Path(a.out) / 'best.fcl'}")
        return 0 if r["fuzzygen_exit"] == 0 else 1
    r = optimize(cfg, a.out, workers=a.workers, scheduler=a.scheduler, plant=plant, progress=not a.no_progress)
    print(f"tools/optimize: mean a_w {r['before_mean_a_w_mps2']:.4f} -> {r['after_mean_a_w_mps2']:.4f} m/s^2"
          f"{'' if r['converged'] else ' (not converged)'} after {r['generations_run']} generations, "
          f"{r['wall_s']:.0f} s; {Path(a.out) / 'best.fcl'}, "
          f"report {Path(a.out) / 'report.md'}")
    if r["fuzzygen_exit"] != 0:
        print(f"tools/optimize: tools/fuzzygen failed on best.fcl (exit {r['fuzzygen_exit']}): {r['fuzzygen_stderr']}",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
