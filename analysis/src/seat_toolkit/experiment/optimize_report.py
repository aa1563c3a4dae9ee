"""The outputs of ``tools/optimize``: best.fcl and its tables, history.csv + convergence.png, front.csv,
result.json and report.md (formats: :mod:`seat_toolkit.experiment.optimize`)."""
from __future__ import annotations

import csv
import io
import json
import textwrap
from pathlib import Path

from seat_toolkit.experiment import optimize_vars as ov
from seat_toolkit.experiment.optimize_ga import PENALTY
from seat_toolkit.experiment.optimize_spec import OBJECTIVES, constraint_text
from seat_toolkit.fcl import variant as fcl
from seat_toolkit.files import write_atomic, write_with

HISTORY_FIELDS = ["generation", "n_evals", "hypervolume", "hv_gain_pct_over_window", "n_front",
                  "best_feasible", "best_f1", "best_f2", "best_max_violation", "norm_f1", "norm_f2"]
TIMING_FIELDS = ["generation", "n_evals", "wall_s"]



def append_history(out_dir: Path, row: dict) -> None:
    """Add one generation to ``history.csv`` and its wall time to ``timing.csv`` (generation 1 starts the files
    afresh), as the search runs. The wall time depends on the machine (and on replays from the journal), so it
    is kept out of history.csv, result.json and report.md, which a rerun or another cluster reproduces."""
    for name, fields in (("history.csv", HISTORY_FIELDS), ("timing.csv", TIMING_FIELDS)):
        path = Path(out_dir) / name
        new = row["generation"] == 1 or not path.exists()
        with open(path, "w" if new else "a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=fields)
            if new:
                w.writeheader()
            w.writerow({k: ("" if row.get(k) is None else row[k]) for k in fields})


def convergence_png(path: Path, history: list, objectives: list, title: str) -> None:
    """The convergence curve: hypervolume and the chosen controller's objectives per generation."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gen = [h["generation"] for h in history]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    a1.plot(gen, [h["hypervolume"] for h in history], "o-", ms=3)
    a1.set_ylabel("hypervolume of the front\n(objectives / template's, ref. 1.1)")
    a1.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=9)
    a1.grid(alpha=0.3)
    for k, o in enumerate(objectives[:2]):
        a2.plot(gen, [h[f"best_f{k + 1}"] for h in history], "o-", ms=3, label=f"{o} ({OBJECTIVES[o][1]})")
    a2.set_xlabel("generation")
    a2.set_ylabel("chosen controller")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    fig.tight_layout()
    try:
        write_with(path, lambda tmp: fig.savefig(tmp, dpi=110), mode=None)
    finally:
        plt.close(fig)


def _mean(rows, key):
    if rows is None or not rows or any(r.get("status") != "ok" for r in rows):
        return None
    return sum(float(r[key]) for r in rows) / len(rows)


def _summary(rows) -> dict:
    """Mean a_w, mean VDV, max travel, summed end-stop impacts of a controller's rows (None if a run failed)."""
    ok = rows is not None and rows and all(r.get("status") == "ok" for r in rows)
    return {"mean_a_w_mps2": _mean(rows, "a_w_mps2"), "mean_vdv_mps175": _mean(rows, "vdv_mps175"),
            "max_travel_m": max(float(r["defl_max_abs_m"]) for r in rows) if ok else None,
            "end_stop_impacts": sum(int(r.get("end_stop_impacts", 0)) for r in rows) if ok else None}


def _scenario_table(scenarios: list, before: list, after: list) -> list:
    """Per scenario: a_w, travel, VDV, end-stop impacts and status before and after."""
    keys = (("a_w_mps2", "a_w_mps2"), ("travel_m", "defl_max_abs_m"), ("vdv_mps175", "vdv_mps175"),
            ("end_stop_impacts", "end_stop_impacts"), ("status", "status"))
    return [{"scenario": sc["name"], **{f"{w}_{k}": r.get(f) for w, r in (("before", b), ("after", a))
                                        for k, f in keys}}
            for sc, b, a in zip(scenarios, before, after)]


def _front_csv(path: Path, front: list, objectives: list) -> None:
    f = io.StringIO(newline="")
    w = csv.writer(f)
    w.writerow([OBJECTIVES[o][0] for o in objectives] +
               ["rules", "scale_e", "scale_ec", "out_centres_Nspm"])
    for it in front:
        d = ov.describe(it["c"])
        w.writerow(it["F"] + [" ".join(map(str, d["rules"])), d["scale_e"], d["scale_ec"],
                              " ".join(f"{v:g}" for v in d["out_centres_Nspm"] or [])])
    write_atomic(path, f.getvalue(), mode=None)


def write_results(cfg: dict, ctx: dict, search: dict, base: dict, best: dict, rows: dict) -> dict:
    """best.fcl, tables/, front.csv, convergence.png, result.json and report.md; returns result.json's dict."""
    from seat_toolkit.experiment.optimize import fuzzygen

    out_dir, enc = ctx["out_dir"], ctx["enc"]
    s0, s1 = _summary(rows["before"]), _summary(rows["after"])
    h0, h1 = _summary(rows["holdout_before"]), _summary(rows["holdout_after"])
    hist = search["history"]
    conv = (f"converged after {len(hist)} generations (hypervolume +{cfg['convergence_tol_pct']} % or less over "
            f"{cfg['convergence_window']})" if search["converged"] else
            f"not converged after {len(hist)} generations")
    held = (f" Held-out seeds {cfg['holdout_seeds']}: mean a_w {h0['mean_a_w_mps2']:.4f} -> "
            f"{h1['mean_a_w_mps2']:.4f} m/s^2." if h0["mean_a_w_mps2"] and h1["mean_a_w_mps2"] else "")
    f0, f1 = s0["mean_a_w_mps2"], s1["mean_a_w_mps2"]
    note = (f"Generated by tools/optimize{' ' + cfg['spec_path'] if cfg.get('spec_path') else ''} (NSGA-II, seed "
            f"{cfg['seed']}, population {cfg['population']}, {conv}): objectives {', '.join(cfg['objectives'])} "
            f"over {len(cfg['scenarios'])} runs, {constraint_text(cfg)}. Mean a_w "
            f"{f0 if f0 is None else round(f0, 4)} -> {f1 if f1 is None else round(f1, 4)} m/s^2.{held} The rule "
            f"block and the term points are the search's; the rest, comments included, is the template "
            f"{Path(cfg['fcl']).name}.")
    best_fcl = out_dir / "best.fcl"
    write_atomic(best_fcl, ov.variant_text(enc, best, note=note))
    gen = fuzzygen(best_fcl, out_dir / "tables")
    front = search["archive"].front()
    _front_csv(out_dir / "front.csv", front, cfg["objectives"])
    if hist:
        convergence_png(out_dir / "convergence.png", hist, cfg["objectives"], f"tools/optimize {cfg['seat']}: {conv}")
    d = ov.describe(best)
    result = {"seed": cfg["seed"], "generations": cfg["generations"], "generations_run": len(hist),
              "converged": search["converged"], "population": cfg["population"], "seat": cfg["seat"],
              "objectives": cfg["objectives"], "travel_limit_m": ctx["lims"][0],
              "tune_out_centres": enc.tune_out, "tune_input_ranges": enc.tune_in,
              "damper_range_Nspm": [enc.base_out[0], enc.base_out[4]],
              "max_end_stop_impacts": cfg.get("max_end_stop_impacts"), "vdv_limit_mps175": cfg.get("vdv_limit_mps175"),
              "seeds": cfg.get("seeds"), "holdout_seeds": cfg.get("holdout_seeds"), "spec": cfg.get("spec_path"),
              "baseline_fcl": cfg["fcl"], "baseline_rules": enc.base_rules, "best_rules": best["rules"],
              "best_out_centres_Nspm": best.get("out") or fcl.read_out_centres(enc.template),
              "best_e_centres_m": best.get("e") or enc.base_e, "best_ec_centres_mps": best.get("ec") or enc.base_ec,
              "best_scale_e": d["scale_e"], "best_scale_ec": d["scale_ec"],
              "before_mean_a_w_mps2": f0 if f0 is not None else PENALTY,
              "after_mean_a_w_mps2": f1 if f1 is not None else PENALTY,
              "before": s0, "after": s1, "holdout_before": h0, "holdout_after": h1,
              "improvement_pct": 100.0 * (f0 - f1) / f0 if f0 and f1 is not None else None,
              "front": [{"F": it["F"], **ov.describe(it["c"])} for it in front],
              "scenarios": _scenario_table(cfg["scenarios"], rows["before"], rows["after"]),
              "holdout_scenarios": (_scenario_table(cfg["holdout_scenarios"], rows["holdout_before"],
                                                    rows["holdout_after"]) if rows["holdout_before"] else []),
              "best_fcl": str(best_fcl), "tables_dir": str(out_dir / "tables"),
              "fuzzygen_exit": gen.returncode, "fuzzygen_stderr": gen.stderr.strip()[-2000:],
              "n_evaluations": sum(1 for _ in open(ctx["journal"])) if ctx["journal"].exists() else 0}
    write_atomic(out_dir / "result.json", json.dumps(result, indent=2) + "\n")
    write_atomic(out_dir / "report.md", report_md(cfg, result, conv))
    return result


def _rule_table_md(table) -> str:
    lines = ["| ec \\ e | " + " | ".join(fcl.IN_TERMS) + " |", "|---" * 6 + "|"]
    for iec, row in enumerate(table):
        lines.append(f"| **{fcl.IN_TERMS[iec]}** | " + " | ".join(fcl.OUT_TERMS[v] for v in row) + " |")
    return "\n".join(lines)


def _fmt(v, scale=1.0, d=4):
    return "failed" if v is None else f"{v * scale:.{d}f}"


def _table_md(per: list) -> list:
    lines = ["| run | a_w before (m/s²) | a_w after (m/s²) | change | travel before (mm) | travel after (mm) "
             "| VDV before | VDV after (m/s^1.75) | end-stop impacts before/after |",
             "|---|---|---|---|---|---|---|---|---|"]
    for p in per:
        b, a = p["before_a_w_mps2"], p["after_a_w_mps2"]
        ch = f"{100 * (a - b) / b:+.1f} %" if b and a is not None else "-"
        lines.append(f"| {p['scenario']} | {_fmt(b)} | {_fmt(a)} | {ch} | {_fmt(p['before_travel_m'], 1e3, 1)} | "
                     f"{_fmt(p['after_travel_m'], 1e3, 1)} | {_fmt(p['before_vdv_mps175'], 1, 3)} | "
                     f"{_fmt(p['after_vdv_mps175'], 1, 3)} | {p['before_end_stop_impacts']}/"
                     f"{p['after_end_stop_impacts']} |")
    return lines


def _summary_md(name: str, b: dict, a: dict) -> str:
    return (f"| {name} | {_fmt(b['mean_a_w_mps2'])} → {_fmt(a['mean_a_w_mps2'])} | "
            f"{_fmt(b['mean_vdv_mps175'], 1, 3)} → {_fmt(a['mean_vdv_mps175'], 1, 3)} | "
            f"{_fmt(b['max_travel_m'], 1e3, 1)} → {_fmt(a['max_travel_m'], 1e3, 1)} | "
            f"{b['end_stop_impacts']} → {a['end_stop_impacts']} |")


def report_md(cfg: dict, result: dict, conv: str) -> str:
    """report.md: the template against the chosen controller on the tuning and the held-out seeds, the front,
    the convergence, the rule tables."""
    lines = [f"# Controller optimisation: {cfg['seat']}, {len(cfg['scenarios'])} runs", "",
             f"NSGA-II (pymoo) seed {cfg['seed']}, population {cfg['population']}, {conv}; "
             f"{result['n_evaluations']} plant runs in the journal (wall time per generation: `timing.csv`). Objectives: "
             f"{', '.join(OBJECTIVES[o][2] for o in cfg['objectives'])}; constraints: {constraint_text(cfg)}; "
             f"damper range {result['damper_range_Nspm'][0]:g} .. {result['damper_range_Nspm'][1]:g} N·s/m; "
             f"controller `float` with the candidate's `--set fuzzy.*`. Curve: `history.csv`, `convergence.png`; "
             f"Pareto front ({len(result['front'])} controllers): `front.csv`.", "",
             "| seeds | mean a_w (m/s²) template → chosen | mean VDV (m/s^1.75) | max travel (mm) | end-stop impacts |",
             "|---|---|---|---|---|", _summary_md(f"tuning {cfg['seeds']}", result["before"], result["after"])]
    if result["holdout_scenarios"]:
        lines.append(_summary_md(f"held out {cfg['holdout_seeds']}", result["holdout_before"],
                                 result["holdout_after"]))
    lines += ["", "## Tuning runs", ""] + _table_md(result["scenarios"])
    if result["holdout_scenarios"]:
        lines += ["", "## Held-out runs", ""] + _table_md(result["holdout_scenarios"])
    lines += ["", "## Template rules (" + Path(cfg["fcl"]).name + ")", "", _rule_table_md(fcl.unflat(result["baseline_rules"])),
              "", "## Chosen rules", "", _rule_table_md(fcl.unflat(result["best_rules"])), "",
              f"Input ranges: e x{result['best_scale_e']:.4g} (centres {result['best_e_centres_m']} m), "
              f"ec x{result['best_scale_ec']:.4g} ({result['best_ec_centres_mps']} m/s); output centres "
              f"{result['best_out_centres_Nspm']} N·s/m.", "",
              f"Chosen controller: `best.fcl`; firmware tables: `tables/` (`tools/fuzzygen` exit "
              f"{result['fuzzygen_exit']}).", ""]
    return "\n".join(lines)
