"""``tools/optimize --baseline constant|end_stop SPEC -o DIR``: the baseline tables, tuned by a sweep on the spec's runs.

Both baselines are ordinary FCL tables (the template with other rules and term centres), so they run
through the same controller, the same deflection sensor and the same firmware checks as any table.

``constant``: every rule gives the term M and M is the symmetric triangle centred on C, so the centroid is
exactly C for every input (firmware and float alike): constant damping. C sweeps the damper's range
(``damper_min_Nspm`` .. ``damper_max_Nspm``, default the template's RANGE) in steps of
:data:`CONSTANT_STEP_NSPM`; the term centres are C - 2d .. C + 2d with d = min(25, (C - lo)/2, (hi - C)/2)
N*s/m, inside the damper's range.

``end_stop`` (the idea of LORD's US 6 424 894: high damping when the seat moves fast towards an end stop):
B when the deflection e is big and moving further out (e PB with ec PS/PB, e NB with ec NS/NB), M when e is
small but moving fast outwards (e PS with ec PB, e NS with ec NB), S elsewhere (soft mid-stroke). Swept:
the e range (the deflection at which "near the stop" is reached: :data:`END_STOP_E_RANGES_M`), the ec range
(:data:`END_STOP_EC_RANGES_MPS`) and the soft level (the S centre: :data:`END_STOP_SOFT_NSPM` above the
damper's minimum; the other centres evenly up to the damper's maximum, the B centre).

The pick: the lowest mean a_w over the spec's runs among the candidates within its constraints (travel,
end-stop impacts, VDV) - the optimiser's objective and constraints. Outputs in DIR: ``best.fcl``,
``tables/`` (tools/fuzzygen), ``sweep.csv`` (every candidate), ``result.json``, ``report.md``, ``evals.jsonl``.
"""
from __future__ import annotations

import csv
import io
import json

from seat_toolkit import files
from seat_toolkit.experiment import optimize_vars as ov
from seat_toolkit.experiment.optimize_spec import constraint_text

CONSTANT_STEP_NSPM = 25.0
END_STOP_E_RANGES_M = (0.015, 0.02, 0.025, 0.03)   # m; within optimize_vars.INPUT_MARGIN_LSB of the int16 format
END_STOP_EC_RANGES_MPS = (0.1, 0.2, 0.3)
END_STOP_SOFT_NSPM = (0.0, 100.0, 200.0, 300.0, 400.0, 500.0, 600.0)
S, MS, M, MB, B = range(5)


def constant_controller(c_Nspm: float, lo: float, hi: float) -> dict:
    """The table whose output is exactly ``c_Nspm`` N*s/m everywhere (all rules M, M centred on it)."""
    d = min(25.0, (c_Nspm - lo) / 2.0, (hi - c_Nspm) / 2.0)
    if not d > 0:
        raise ValueError(f"constant damping {c_Nspm} N*s/m must lie strictly inside the damper range {lo} .. {hi}")
    d = float(int(d * 16) / 16)  # on the firmware's 1/16 N*s/m grid
    return {"rules": [M] * 25, "out": [c_Nspm - 2 * d, c_Nspm - d, c_Nspm, c_Nspm + d, c_Nspm + 2 * d],
            "e": None, "ec": None, "label": f"C = {c_Nspm:g} N*s/m"}


def end_stop_rules() -> list:
    """The 25 consequents ``rule[ec][e]`` of the end-stop table (module docstring)."""
    t = [[S] * 5 for _ in range(5)]          # t[ec][e]; terms NB, NS, Z, PS, PB = 0..4
    for ec in (3, 4):
        t[ec][4] = B                          # e PB moving out
    for ec in (0, 1):
        t[ec][0] = B                          # e NB moving out
    t[4][3] = M                               # e PS moving out fast
    t[0][1] = M                               # e NS moving out fast
    return [v for row in t for v in row]


def end_stop_controller(e_range_m: float, ec_range_mps: float, soft_offset_Nspm: float, lo: float, hi: float) -> dict:
    """The end-stop table: input ranges (outer centres) in m and m/s, the S centre ``soft_offset_Nspm`` above the
    damper minimum ``lo``, the B centre at its maximum ``hi`` (N*s/m), the centres between evenly spaced."""
    def sym(r, lsb):
        h = round(round(r / 2 / lsb) * lsb, 7)
        return [-2 * h, -h, 0.0, h, 2 * h]

    s = lo + soft_offset_Nspm
    step = (hi - s) / 4.0
    return {"rules": end_stop_rules(), "out": [s] + [s + round(k * step * 16) / 16 for k in (1, 2, 3)] + [hi],
            "e": sym(e_range_m, 1e-6), "ec": sym(ec_range_mps, 1e-5),
            "label": f"e range {e_range_m:g} m, ec range {ec_range_mps:g} m/s, soft {s:g} N*s/m"}


def candidates(kind: str, enc: ov.Encoding) -> list:
    """The swept controllers of a baseline."""
    lo, hi = enc.base_out[0], enc.base_out[4]
    if kind == "constant":
        n = int((hi - lo) // CONSTANT_STEP_NSPM)
        return [constant_controller(lo + k * CONSTANT_STEP_NSPM, lo, hi) for k in range(1, n + 1)
                if lo + k * CONSTANT_STEP_NSPM < hi]
    if kind == "end_stop":
        return [end_stop_controller(er, ecr, s, lo, hi) for er in END_STOP_E_RANGES_M
                for ecr in END_STOP_EC_RANGES_MPS for s in END_STOP_SOFT_NSPM if lo + s < hi]
    raise ValueError(f"unknown baseline {kind!r} (constant, end_stop)")


def run(kind: str, cfg: dict, out_dir, workers: int | None = None, scheduler: str | None = None,
        plant: str | None = None, client=None) -> dict:
    """Sweep the baseline ``kind`` over the spec's runs (and its held-out seeds); write the outputs."""
    from seat_toolkit.experiment import optimize as opt

    ctx = opt.eval_context(cfg, out_dir, plant)
    out_dir, enc, plant = ctx["out_dir"], ctx["enc"], ctx["plant"]
    cands = [c for c in candidates(kind, enc) if ov.firmware_problem(enc, c) is None]
    with opt.client_or_local(client, scheduler, workers) as cl:
        rows = opt.plant_rows(cfg, ctx, cl, cfg["scenarios"], cands)
        table = []
        for c, r in zip(cands, rows):
            aw, g = opt.score(r, *ctx["lims"])
            vdv = opt.objective_values(r, ["vdv"])[0]
            table.append({"candidate": c["label"], "mean_a_w_mps2": aw, "mean_vdv_mps175": vdv,
                          "max_travel_m": max(float(x.get("defl_max_abs_m", 0.0)) for x in r),
                          "end_stop_impacts": sum(int(x.get("end_stop_impacts", 0)) for x in r),
                          "feasible": max(g) <= 0.0, "c": c})
        feas = [t for t in table if t["feasible"]]
        pick = min(feas or table, key=lambda t: t["mean_a_w_mps2"])
        hold = opt.plant_rows(cfg, ctx, cl, cfg["holdout_scenarios"], [pick["c"]])[0] \
            if cfg["holdout_scenarios"] else None
    return _write(kind, cfg, ctx, table, pick, hold)


def _write(kind: str, cfg: dict, ctx: dict, table: list, pick: dict, hold) -> dict:
    """best.fcl, tables/, sweep.csv, result.json, report.md of a baseline sweep."""
    from seat_toolkit.experiment.optimize import fuzzygen, objective_values

    out_dir, enc = ctx["out_dir"], ctx["enc"]
    h_aw = objective_values(hold, ["a_w"])[0] if hold else None
    h_sum = ({"max_travel_m": max(float(x.get("defl_max_abs_m", 0.0)) for x in hold),
              "end_stop_impacts": sum(int(x.get("end_stop_impacts", 0)) for x in hold),
              "mean_vdv_mps175": objective_values(hold, ["vdv"])[0]} if hold else None)
    words = {"constant": "constant damping (every rule M, M centred on C)",
             "end_stop": "end-stop table (firm when moving towards a stop, soft mid-stroke)"}[kind]
    summary = (f"{pick['candidate']}: mean a_w {pick['mean_a_w_mps2']:.4f} m/s^2 over {len(cfg['scenarios'])} runs"
               + (f", {h_aw:.4f} on the held-out seeds {cfg['holdout_seeds']} ({h_sum['end_stop_impacts']} end-stop "
                  f"impacts, max travel {1e3 * h_sum['max_travel_m']:.1f} mm)" if h_aw is not None else "")
               + ("" if pick["feasible"] else " (no candidate met the constraints: the lowest a_w shown)"))
    note = (f"Baseline: {words}. Generated by tools/optimize --baseline {kind} "
            f"{cfg.get('spec_path', '')}: the lowest mean a_w of {len(table)} candidates on {cfg['seat']} over "
            f"{len(cfg['scenarios'])} runs with {constraint_text(cfg)}; {summary}.")
    best_fcl = out_dir / "best.fcl"
    files.write_atomic(best_fcl, ov.variant_text(enc, pick["c"], note=note), mode=None)
    gen = fuzzygen(best_fcl, out_dir / "tables")
    fields = ["candidate", "mean_a_w_mps2", "mean_vdv_mps175", "max_travel_m", "end_stop_impacts", "feasible"]
    f = io.StringIO(newline="")
    w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
    w.writeheader()
    w.writerows(table)
    files.write_atomic(out_dir / "sweep.csv", f.getvalue(), mode=None)
    result = {"baseline": kind, "seat": cfg["seat"], "spec": cfg.get("spec_path"), "n_candidates": len(table),
              "pick": {k: v for k, v in pick.items() if k != "c"}, "controller": ov.describe(pick["c"]),
              "holdout_seeds": cfg.get("holdout_seeds"), "holdout_mean_a_w_mps2": h_aw, "holdout": h_sum, "summary": summary,
              "best_fcl": str(best_fcl), "fuzzygen_exit": gen.returncode, "fuzzygen_stderr": gen.stderr.strip()[-2000:]}
    files.write_atomic(out_dir / "result.json", json.dumps(result, indent=2) + "\n", mode=None)
    lines = [f"# Baseline `{kind}`: {cfg['seat']}, {len(cfg['scenarios'])} runs", "", note, "",
             "| candidate | mean a_w (m/s²) | mean VDV (m/s^1.75) | max travel (mm) | end-stop impacts | feasible |",
             "|---|---|---|---|---|---|"]
    for t in sorted(table, key=lambda t: t["mean_a_w_mps2"]):
        lines.append(f"| {t['candidate']} | {t['mean_a_w_mps2']:.4f} | {t['mean_vdv_mps175']:.3f} | "
                     f"{1e3 * t['max_travel_m']:.1f} | {t['end_stop_impacts']} | {t['feasible']} |")
    files.write_atomic(out_dir / "report.md", "\n".join(lines) + "\n", mode=None)
    result["fuzzygen_exit"] = gen.returncode
    return result
