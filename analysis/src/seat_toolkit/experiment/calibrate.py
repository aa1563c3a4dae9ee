"""Calibration of the plant's unstated readings against the paper's evidence (``plant_sim/calibrate``).

    plant_sim/calibrate SPEC.toml -o DIR [--workers N] [--scheduler tcp://HOST:PORT] [--plant PATH]

The spec (``plant_sim/calibration/calibrate.toml``) names, *before* anything runs, the base profile, the
record length and seeds, the parameter ranges (a grid), the three targets and the objective's weights.
Every grid point is run for the passive seat (``ps``) and the measured configuration (``ps_qzss``) and
every seed, on the sweep machinery (:mod:`seat_toolkit.experiment.sweep`: Dask, one task per run, journalled in
``DIR/sweep/runs.jsonl``, so an interrupted calibration resumes where it stopped). Only these targets enter
the objective (plant_sim/MODEL.md section K), each as the mean over the seeds:

(a) ``ps_qzss``: the 0.5-4 Hz seat-PSD peak within ``psd_tolerance`` of ``psd_peak_m2ps3`` (Tab. 7's
    PS+QZSS value, the configuration the paper measured);
(b) ``ps``: the 95th percentiles of |e| and |ec| at most ``e_p95_max_m`` / ``ec_p95_max_mps`` (Tab. 1);
(c) the cab-floor a_w at most ``floor_a_w_max_mps2``.

The semi-active seats and the paper's ranking of the four seats are not run here: they are hold-out
predictions. Objective of a grid point (smaller is better)::

    J = r_a^2 + sum_h (h / hinge_scale)^2 + prior_weight * sum_k d_k^2
    r_a = (P / P_target - 1) / psd_tolerance
    h   = max(0, x / limit - 1)           for the (b) and (c) limits
    d_k = distance of parameter k from its paper-literal value, in units of its range (log for scale = "log")

The last term only breaks ties between points that meet the targets equally well (the smallest change from
the paper's own estimates wins). Writes ``DIR/calibration.json`` (every grid point, the choice, residuals,
seed spread), ``DIR/calibration.md``, ``DIR/calibration.png`` and ``DIR/chosen.toml`` (the chosen values
as a profile overlay fragment). Bad spec: one line naming file, line and field, exit 2, nothing written.
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import tomllib
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.constants import PAPER_PSD_PEAK_HZ, PASSIVE
from seat_toolkit.experiment import cli_options
from seat_toolkit.experiment.spec import PROFILES, Spec, SpecError, _line_of, expand_range, format_value, make_run

TARGET_KEYS = {"psd_peak_m2ps3": (1e-6, 100.0), "psd_tolerance": (0.01, 1.0), "e_p95_max_m": (1e-4, 0.2),
               "ec_p95_max_mps": (1e-3, 5.0), "floor_a_w_max_mps2": (0.01, 50.0)}
#: the files written into the output folder (besides sweep/), each through a temporary name and a rename
OUTPUTS = ("calibration.json", "calibration.md", "chosen.toml", "calibration.png")
OBJ_KEYS = {"prior_weight": (0.0, 10.0), "hinge_scale": (1e-3, 10.0)}


def _where(src: str, text: str, key: str) -> str:
    line = _line_of(text, key)
    return f"{src}:{line}" if line else src


def load_calibration_spec(path) -> dict:
    """Parse and check a calibration spec.

    Parameters
    ----------
    path : path-like
        The TOML spec.

    Returns
    -------
    dict
        ``profile``, ``duration_s``, ``seeds``, ``skip_s``, ``ranges`` (key -> dict with ``values``,
        ``paper``, ``scale``), ``targets``, ``objective``.

    Raises
    ------
    SpecError
        One line naming file, line and field.
    """
    src = str(path)
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise SpecError(f"{src}: cannot read ({e.strerror})") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{src}: TOML syntax error: {e}") from None
    for sec in doc:
        if sec not in ("run", "ranges", "targets", "objective"):
            raise SpecError(f"{_where(src, text, sec)}: unknown table [{sec}] (run, ranges, targets, objective)")
    run = doc.get("run", {})
    out = {"profile": run.get("profile", "calibrated"), "duration_s": run.get("duration", 120.0),
           "seeds": run.get("seeds", [1, 2, 3]), "skip_s": run.get("skip_s", 0.0), "refine": run.get("refine", 0)}
    for k in run:
        if k not in ("profile", "duration", "seeds", "skip_s", "refine"):
            raise SpecError(f"{_where(src, text, k)}: [run] unknown field '{k}' (profile, duration, seeds, skip_s, "
                            f"refine)")
    rf = out["refine"]
    if isinstance(rf, bool) or not isinstance(rf, int) or not 0 <= rf <= 4:
        raise SpecError(f"{_where(src, text, 'refine')}: [run] refine must be an integer 0..4, got {rf!r}")
    if out["profile"] not in PROFILES:
        raise SpecError(f"{_where(src, text, 'profile')}: [run] profile must be one of {', '.join(PROFILES)}")
    d = out["duration_s"]
    if isinstance(d, bool) or not isinstance(d, (int, float)) or not 120 <= d <= 36000:
        raise SpecError(f"{_where(src, text, 'duration')}: [run] duration must be 120..36000 s (targets are "
                        f"means of >= 120 s records), got {d!r}")
    s = out["seeds"]
    if (not isinstance(s, list) or len(s) < 3 or len(set(map(repr, s))) != len(s)
            or not all(isinstance(x, int) and not isinstance(x, bool) and 0 <= x < 2**63 for x in s)):
        raise SpecError(f"{_where(src, text, 'seeds')}: [run] seeds must be >= 3 distinct integers 0..2^63-1, got {s!r}")
    sk = out["skip_s"]
    if isinstance(sk, bool) or not isinstance(sk, (int, float)) or not 0 <= sk < d / 2:
        raise SpecError(f"{_where(src, text, 'skip_s')}: [run] skip_s must be 0 <= skip_s < duration/2, got {sk!r}")
    ranges = {}
    rdoc = doc.get("ranges", {})
    if not rdoc:
        raise SpecError(f"{src}: [ranges] must name at least one plant key")
    for key, spec in rdoc.items():
        w = _where(src, text, key)
        if not isinstance(spec, dict) or "paper" not in spec:
            raise SpecError(f"{w}: [ranges] '{key}' must be a table with 'paper' (the paper-literal value) and "
                            f"'values' or start/stop/num")
        scale = spec.get("scale", "lin")
        if scale not in ("lin", "log"):
            raise SpecError(f"{w}: [ranges] '{key}' scale must be lin or log, got {scale!r}")
        grid = {k: v for k, v in spec.items() if k not in ("paper", "scale")}
        if set(grid) == {"values"}:
            vals = expand_range(grid["values"], w)
        elif set(grid) == {"start", "stop", "num"} and scale == "log":
            a, b, n = float(grid["start"]), float(grid["stop"]), int(grid["num"])
            if a <= 0 or b <= a or n < 2:
                raise SpecError(f"{w}: [ranges] '{key}' log range needs 0 < start < stop and num >= 2")
            vals = [float(f"{a * (b / a) ** (i / (n - 1)):.6g}") for i in range(n)]
        else:
            vals = expand_range(grid, w)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals + [spec["paper"]]):
            raise SpecError(f"{w}: [ranges] '{key}' values and paper must be numbers")
        if scale == "log" and min(vals + [spec["paper"]]) <= 0:
            raise SpecError(f"{w}: [ranges] '{key}' log scale needs positive values")
        ranges[key] = {"values": [float(v) for v in vals], "paper": float(spec["paper"]), "scale": scale}
    targets = doc.get("targets", {})
    for k, (lo, hi) in TARGET_KEYS.items():
        v = targets.get(k)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
            raise SpecError(f"{_where(src, text, k)}: [targets] {k} must be a number in [{lo:g}, {hi:g}], got {v!r}")
    for k in targets:
        if k not in TARGET_KEYS:
            raise SpecError(f"{_where(src, text, k)}: [targets] unknown field '{k}' ({', '.join(TARGET_KEYS)})")
    obj = {"prior_weight": 0.01, "hinge_scale": 0.1}
    for k, v in doc.get("objective", {}).items():
        if k not in OBJ_KEYS:
            raise SpecError(f"{_where(src, text, k)}: [objective] unknown field '{k}' ({', '.join(OBJ_KEYS)})")
        lo, hi = OBJ_KEYS[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
            raise SpecError(f"{_where(src, text, k)}: [objective] {k} must be in [{lo:g}, {hi:g}], got {v!r}")
        obj[k] = float(v)
    out.update(ranges=ranges, targets={k: float(targets[k]) for k in TARGET_KEYS}, objective=obj,
               source=src)
    return out


def grid_points(cal: dict) -> list:
    """The grid: a list of dicts key -> value, in the spec's key order (cartesian product)."""
    keys = list(cal["ranges"])
    return [dict(zip(keys, combo)) for combo in itertools.product(*(cal["ranges"][k]["values"] for k in keys))]


def refine_points(cal: dict, best: dict, spacing: dict) -> tuple:
    """The next stage's grid: each axis at the best value and half a grid step either side (within the range).

    Parameters
    ----------
    cal : dict
        The parsed spec (ranges: bounds and scale).
    best : dict
        key -> value of the best point so far.
    spacing : dict
        key -> the current grid step of each axis (a ratio for log axes, a difference for linear ones).

    Returns
    -------
    (points, spacing) : (list of dict, dict)
        The new grid points and the halved steps.
    """
    axes, new_sp = [], {}
    for k, r in cal["ranges"].items():
        lo, hi, v, h = min(r["values"]), max(r["values"]), best[k], spacing[k]
        if r["scale"] == "log":
            h2 = math.sqrt(h)
            cand = [v / h2, v, v * h2]
        else:
            h2 = h / 2
            cand = [v - h2, v, v + h2]
        axes.append(sorted({float(f"{c:.6g}") for c in cand if lo * (1 - 1e-9) <= c <= hi * (1 + 1e-9)}))
        new_sp[k] = h2
    keys = list(cal["ranges"])
    return [dict(zip(keys, combo)) for combo in itertools.product(*axes)], new_sp


def initial_spacing(cal: dict) -> dict:
    """Grid step of each axis of the first stage (largest gap between its sorted values)."""
    sp = {}
    for k, r in cal["ranges"].items():
        v = sorted(r["values"])
        if len(v) < 2:
            sp[k] = 1.0 if r["scale"] == "log" else 0.0
        elif r["scale"] == "log":
            sp[k] = max(b / a for a, b in zip(v, v[1:]))
        else:
            sp[k] = max(b - a for a, b in zip(v, v[1:]))
    return sp


def sweep_spec(cal: dict, points: list | None = None) -> Spec:
    """The sweep of the calibration: every grid point x seat (ps, ps_qzss) x seed."""
    runs = []
    for pt in (grid_points(cal) if points is None else points):
        for seat in PASSIVE:  # the calibration runs the passive seats
            for seed in cal["seeds"]:
                runs.append(make_run({"seat": seat, "profile": cal["profile"], "duration": float(cal["duration_s"]),
                                      "seed": seed}, dict(pt)))
    return Spec(runs=runs, keep_csv=False, skip_s=float(cal["skip_s"]), source=cal["source"])


def prior_distance(pt: dict, ranges: dict) -> float:
    """Sum of squared distances of a grid point from the paper-literal values, in units of each range.

    Parameters
    ----------
    pt : dict
        key -> value of the grid point.
    ranges : dict
        The spec's ranges (``values``, ``paper``, ``scale``).
    """
    d2 = 0.0
    for k, v in pt.items():
        r = ranges[k]
        lo, hi = min(r["values"]), max(r["values"])
        if r["scale"] == "log":
            span = math.log(hi / lo) if hi > lo else 1.0
            d = math.log(v / r["paper"]) / span
        else:
            span = (hi - lo) if hi > lo else 1.0
            d = (v - r["paper"]) / span
        d2 += d * d
    return d2


def residuals(m: dict, targets: dict) -> dict:
    """Residuals of the three targets from the seed means of a grid point.

    Parameters
    ----------
    m : dict
        Seed means: ``psd_peak_m2ps3`` (ps_qzss, (m/s^2)^2/Hz), ``e_p95_m`` (ps, m), ``ec_p95_mps``
        (ps, m/s), ``floor_a_w_mps2`` (m/s^2).
    targets : dict
        The spec's targets.

    Returns
    -------
    dict
        ``a`` = (P/P_target - 1)/tolerance (|a| <= 1 is inside the band), ``b_e``, ``b_ec``, ``c`` = the
        relative excess over each limit (0 = met), and ``met`` (all three targets met).
    """
    a = (m["psd_peak_m2ps3"] / targets["psd_peak_m2ps3"] - 1.0) / targets["psd_tolerance"]
    b_e = max(0.0, m["e_p95_m"] / targets["e_p95_max_m"] - 1.0)
    b_ec = max(0.0, m["ec_p95_mps"] / targets["ec_p95_max_mps"] - 1.0)
    c = max(0.0, m["floor_a_w_mps2"] / targets["floor_a_w_max_mps2"] - 1.0)
    return {"a": a, "b_e": b_e, "b_ec": b_ec, "c": c, "met": abs(a) <= 1.0 and b_e == 0 and b_ec == 0 and c == 0}


def objective(res: dict, prior_d2: float, obj: dict) -> float:
    """J of a grid point (see the module docstring)."""
    h = obj["hinge_scale"]
    return (res["a"] ** 2 + (res["b_e"] / h) ** 2 + (res["b_ec"] / h) ** 2 + (res["c"] / h) ** 2
            + obj["prior_weight"] * prior_d2)


def _stats(xs: list) -> dict:
    import numpy as np

    a = np.asarray(xs, float)
    return {"mean": float(a.mean()), "min": float(a.min()), "max": float(a.max()),
            "sd": float(a.std(ddof=1)) if a.size > 1 else 0.0, "n": int(a.size)}


def evaluate(cal: dict, rows: list, points: list | None = None) -> dict:
    """Aggregate the sweep rows per grid point, score them and choose.

    Parameters
    ----------
    cal : dict
        The parsed spec.
    rows : list of dict
        Sweep rows (``status``, ``seat``, ``seed``, the metrics, the ``--set`` keys as columns).

    Returns
    -------
    dict
        ``points`` (every grid point: values, per-metric seed statistics, residuals, J, failed runs) and
        ``chosen`` (index of the best point among those whose runs all succeeded, or None).
    """
    keys = list(cal["ranges"])
    by = {}
    for r in rows:
        pt = tuple(float(r.get(f"set.{k}", math.nan)) for k in keys)
        by.setdefault(pt, []).append(r)
    out_points = []
    for pt in (grid_points(cal) if points is None else points):
        tup = tuple(pt[k] for k in keys)
        rs = by.get(tup, [])
        failed = [f"{r.get('label')}: {r.get('error')}" for r in rs if r.get("status") != "ok"]
        ok = [r for r in rs if r.get("status") == "ok"]
        qz = [r for r in ok if r.get("seat") == "ps_qzss"]
        ps = [r for r in ok if r.get("seat") == "ps"]
        entry = {"values": pt, "failed": failed}
        if failed or len(qz) != len(cal["seeds"]) or len(ps) != len(cal["seeds"]):
            entry.update(J=math.inf, met=False)
            out_points.append(entry)
            continue
        st = {"psd_peak_m2ps3": _stats([r["psd_peak_m2ps3"] for r in qz]),
              "psd_peak_hz": _stats([r["psd_peak_hz"] for r in qz]),
              "ps_qzss_a_w_mps2": _stats([r["a_w_mps2"] for r in qz]),
              "e_p95_m": _stats([r["defl_p95_abs_m"] for r in ps]),
              "ec_p95_mps": _stats([r["rate_p95_abs_mps"] for r in ps]),
              "floor_a_w_mps2": _stats([r["floor_a_w_mps2"] for r in ok]),
              "ps_a_w_mps2": _stats([r["a_w_mps2"] for r in ps]),
              "ps_psd_peak_m2ps3": _stats([r["psd_peak_m2ps3"] for r in ps]),
              "end_stop_impacts": _stats([r.get("end_stop_impacts", 0) for r in ok])}
        means = {k: v["mean"] for k, v in st.items()}
        res = residuals(means, cal["targets"])
        d2 = prior_distance(pt, cal["ranges"])
        entry.update(stats=st, residuals=res, prior_d2=d2, J=objective(res, d2, cal["objective"]), met=res["met"])
        out_points.append(entry)
    finite = [i for i, p in enumerate(out_points) if math.isfinite(p["J"])]
    chosen = min(finite, key=lambda i: out_points[i]["J"]) if finite else None
    return {"points": out_points, "chosen": chosen}


def _write_atomic(path: Path, text: str) -> None:
    files.write_atomic(path, text, mode=None)


def render_md(cal: dict, ev: dict) -> str:
    """calibration.md: the spec, the chosen point, its residuals and seed spread, the grid ranked."""
    t = cal["targets"]
    lines = [f"# Plant calibration ({cal['source']})", "",
             f"Base profile `{cal['profile']}`, {cal['duration_s']:g} s per run, seeds {cal['seeds']}, "
             f"seats ps and ps_qzss only (sas, sas_qzss are hold-out predictions); {len(ev['points'])} grid "
             f"points in {len(ev.get('stages', [0]))} stage(s) (grid, then {cal['refine']} refinement(s) at half "
             f"steps about the best point).", "",
             "| key | range (grid) | paper-literal |", "|---|---|---|"]
    for k, r in cal["ranges"].items():
        lines.append(f"| `{k}` | {', '.join(f'{v:g}' for v in r['values'])} ({r['scale']}) | {r['paper']:g} |")
    lines += ["", f"Targets: (a) ps_qzss PSD peak {t['psd_peak_m2ps3']:g} m²s⁻³ ± {100 * t['psd_tolerance']:g} %; "
              f"(b) ps p95 |e| ≤ {t['e_p95_max_m']:g} m, p95 |ec| ≤ {t['ec_p95_max_mps']:g} m/s; "
              f"(c) floor a_w ≤ {t['floor_a_w_max_mps2']:g} m/s².", ""]
    c = ev["chosen"]
    if c is None:
        lines.append("**No grid point completed without failed runs: nothing chosen.**")
        return "\n".join(lines) + "\n"
    p = ev["points"][c]
    st, res = p["stats"], p["residuals"]
    lines += ["## Chosen", "", "| key | value |", "|---|---|"]
    lines += [f"| `{k}` | {v:g} |" for k, v in p["values"].items()]
    lines += ["", f"All three targets met: **{'yes' if res['met'] else 'no'}** (J = {p['J']:.4g}).", "",
              "| target | seed mean | min–max over seeds | limit / target | residual |", "|---|---|---|---|---|"]

    def row(name, s, lim, r):
        return f"| {name} | {s['mean']:.4g} | {s['min']:.4g}–{s['max']:.4g} | {lim} | {r} |"
    lines.append(row("(a) ps_qzss PSD peak 0.5–4 Hz, m²s⁻³", st["psd_peak_m2ps3"], f"{t['psd_peak_m2ps3']:g}",
                     f"{100 * res['a'] * t['psd_tolerance']:+.1f} % ({res['a']:+.2f} of the ±{100 * t['psd_tolerance']:g} % band)"))
    lines.append(row("(b) ps p95 abs(e), m", st["e_p95_m"], f"≤ {t['e_p95_max_m']:g}", f"excess {100 * res['b_e']:.1f} %"))
    lines.append(row("(b) ps p95 abs(ec), m/s", st["ec_p95_mps"], f"≤ {t['ec_p95_max_mps']:g}", f"excess {100 * res['b_ec']:.1f} %"))
    lines.append(row("(c) cab-floor a_w, m/s²", st["floor_a_w_mps2"], f"≤ {t['floor_a_w_max_mps2']:g}", f"excess {100 * res['c']:.1f} %"))
    lines += ["", f"ps_qzss PSD peak frequency: {st['psd_peak_hz']['mean']:.3g} Hz "
              f"({st['psd_peak_hz']['min']:.3g}–{st['psd_peak_hz']['max']:.3g}; paper Tab. 7: {PAPER_PSD_PEAK_HZ:g} Hz). "
              f"ps a_w {st['ps_a_w_mps2']['mean']:.3g} m/s², ps_qzss a_w {st['ps_qzss_a_w_mps2']['mean']:.3g} m/s², "
              f"end-stop impacts per run {st['end_stop_impacts']['mean']:.3g}.", "",
              "## Grid, best first", "",
              "| " + " | ".join(f"`{k}`" for k in cal["ranges"]) + " | PSD peak | p95 e | p95 ec | floor a_w | met | J |",
              "|" + "---|" * (len(cal["ranges"]) + 6)]
    order = sorted(range(len(ev["points"])), key=lambda i: ev["points"][i]["J"])
    for i in order:
        q = ev["points"][i]
        vals = " | ".join(f"{v:g}" for v in q["values"].values())
        if "stats" not in q:
            lines.append(f"| {vals} | failed: {'; '.join(q['failed'])[:200]} | | | | no | inf |")
            continue
        s = q["stats"]
        lines.append(f"| {vals} | {s['psd_peak_m2ps3']['mean']:.3g} | {s['e_p95_m']['mean']:.3g} | "
                     f"{s['ec_p95_mps']['mean']:.3g} | {s['floor_a_w_mps2']['mean']:.3g} | "
                     f"{'yes' if q['met'] else 'no'} | {q['J']:.3g} |")
    return "\n".join(lines) + "\n"


def plot(cal: dict, ev: dict, path: Path) -> None:
    """calibration.png: target metrics against the first range key, one line per other combination."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(cal["ranges"])
    x_key, others = keys[0], keys[1:]
    t = cal["targets"]
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.5))
    groups = {}
    for q in ev["points"]:
        if "stats" in q:
            groups.setdefault(tuple(q["values"][k] for k in others), []).append(q)
    for g, qs in sorted(groups.items()):
        qs.sort(key=lambda q: q["values"][x_key])
        x = [q["values"][x_key] for q in qs]
        lab = ", ".join(f"{k.split('.')[-1]}={v:g}" for k, v in zip(others, g)) or "all"
        for ax, m in zip(axs, ("psd_peak_m2ps3", "e_p95_m", "floor_a_w_mps2")):
            y = [q["stats"][m]["mean"] for q in qs]
            lo = [q["stats"][m]["min"] for q in qs]
            hi = [q["stats"][m]["max"] for q in qs]
            line, = ax.plot(x, y, "o-", ms=3, label=lab)
            ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.12)
    p0, tol = t["psd_peak_m2ps3"], t["psd_tolerance"]
    axs[0].axhspan(p0 * (1 - tol), p0 * (1 + tol), color="g", alpha=0.15)
    axs[0].set_title("(a) ps_qzss seat-PSD peak 0.5-4 Hz, (m/s²)²/Hz")
    axs[1].axhline(t["e_p95_max_m"], color="g")
    axs[1].set_title("(b) ps p95 |e|, m")
    axs[2].axhline(t["floor_a_w_max_mps2"], color="g")
    axs[2].set_title("(c) cab-floor a_w, m/s²")
    c = ev["chosen"]
    for ax in axs:
        if cal["ranges"][x_key]["scale"] == "log":
            ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(x_key)
        if c is not None:
            ax.axvline(ev["points"][c]["values"][x_key], color="k", ls=":", lw=1)
    axs[0].legend(fontsize=6)
    fig.suptitle("plant calibration: seed mean (line) and seed range (band); chosen value dotted")
    fig.tight_layout()
    try:
        files.write_with(path, lambda tmp: fig.savefig(tmp, dpi=110), mode=None)
    finally:
        plt.close(fig)


def chosen_toml(cal: dict, ev: dict) -> str:
    """The chosen values as a TOML fragment of a profile overlay."""
    c = ev["chosen"]
    if c is None:
        return "# no grid point completed: nothing chosen\n"
    p = ev["points"][c]
    secs = {}
    for k, v in p["values"].items():
        sec, leaf = k.split(".", 1)
        secs.setdefault(sec, []).append(f"{leaf} = {format_value(v)}")
    out = [f"# chosen by plant_sim/calibrate {cal['source']} (J = {p['J']:.4g}, targets met: {p['met']})"]
    for sec, kv in secs.items():
        out += ["", f"[{sec}]"] + kv
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = cli_options.Parser(prog="plant_sim/calibrate", description=__doc__.split("\n\n")[0],
                            formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("spec", help="calibration spec (TOML), e.g. plant_sim/calibration/calibrate.toml")
    cli_options.add_shared(ap, out_help="output folder (calibration.{json,md,png}, chosen.toml, sweep/)")
    a, cal, status = cli_options.parse_checked(ap, argv, load_calibration_spec,
                                               out_check=cli_options.files_problem(OUTPUTS))
    if status is not None:
        return status
    plant = cli_options.plant_of(a)
    out = Path(a.out)
    from seat_toolkit.experiment.sweep import dask_client, run_sweep
    points, rows = grid_points(cal), []
    spacing = initial_spacing(cal)
    stages = []
    with dask_client(a.scheduler, a.workers) as client:
        for stage in range(cal["refine"] + 1):
            if stage:
                best = ev["points"][ev["chosen"]]["values"] if ev["chosen"] is not None else None
                if best is None:
                    break
                new, spacing = refine_points(cal, best, spacing)
                seen = {tuple(p.values()) for p in points}
                new = [p for p in new if tuple(p.values()) not in seen]
                points += new
            stages.append(len(points))
            # one sweep folder for all stages: runs already journalled are skipped (resumable)
            rows = run_sweep(sweep_spec(cal, points), out / "sweep", client=client, plant=plant,
                             progress=not a.no_progress, desc=f"calibrate stage {stage}")
            ev = evaluate(cal, rows, points)
    ev["stages"] = stages
    doc = {"spec": {k: v for k, v in cal.items()}, "plant_version": next((r.get("plant_version") for r in rows
                                                                          if r.get("plant_version")), ""),
           "runs": len(rows), "failed_runs": sum(r.get("status") != "ok" for r in rows), **ev}
    _write_atomic(out / "calibration.json", json.dumps(doc, indent=1, default=float, allow_nan=True) + "\n")
    _write_atomic(out / "calibration.md", render_md(cal, ev))
    _write_atomic(out / "chosen.toml", chosen_toml(cal, ev))
    plot(cal, ev, out / "calibration.png")
    c = ev["chosen"]
    if c is None:
        print(f"plant_sim/calibrate: no grid point completed -> {out / 'calibration.md'}", file=sys.stderr)
        return 1
    p = ev["points"][c]
    vals = ", ".join(f"{k}={v:g}" for k, v in p["values"].items())
    r = p["residuals"]
    print(f"plant_sim/calibrate: chosen {vals}; targets met: {r['met']} (a {r['a']:+.2f} of band, b_e "
          f"{r['b_e']:.3f}, b_ec {r['b_ec']:.3f}, c {r['c']:.3f}) -> {out / 'calibration.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
