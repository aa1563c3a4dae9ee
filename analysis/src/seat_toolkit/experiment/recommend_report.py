"""The recommendation as a seat engineer reads it: ``calibrated/candidates.csv``, ``recommendation.md`` and the
section that leads ``index.html`` (figure: a_w against VDV per candidate, the seed spread as error bars, end-stop
impacts marked, the Pareto front; then the table and the exposure hours). The numbers and the rule:
:mod:`seat_toolkit.experiment.recommend`.
"""
from __future__ import annotations

import base64
import csv
import html
import io
import math
import statistics
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.constants import PAPER
from seat_toolkit.experiment import bench_step
from seat_toolkit.experiment import recommend as rc

#: the columns of ``candidates.csv`` (each mean figure followed by its ``_sd``)
CSV_MEANS = ("a_w_mps2", "vdv_mps175", "crest_factor", "mtvv_mps2")
CSV_TAIL = ("iso2631_5_dz_mps2",) + rc.RISK + rc.HOURS + ("end_stop_impacts", "max_travel_m")


def csv_columns() -> list:
    """The header of ``candidates.csv``."""
    cols = ["seat", "controller", "spec", "spec_hash"]
    for m in CSV_MEANS:
        cols += [m, f"{m}_sd"]
    cols += ["vdv_duration_s", "governing_metric"]
    for m in CSV_TAIL:
        cols += [m, f"{m}_sd"]
    return cols + ["note"]


def _csv_value(v) -> str:
    return "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else (
        repr(v) if isinstance(v, float) else str(v))


def csv_rows(table: list) -> list:
    """One row (dict of strings) per seat x candidate, keys :func:`csv_columns`."""
    out = []
    for e in table:
        r = {"seat": e["seat"], "controller": e["controller"], "spec": e["spec"],
             "spec_hash": "" if e["spec_hash"] is None else f"0x{e['spec_hash']:04X}",
             "vdv_duration_s": _csv_value(e["vdv_duration_s"]), "governing_metric": e["governing"] or "",
             "note": e["note"]}
        for m in CSV_MEANS + CSV_TAIL:
            r[m], r[f"{m}_sd"] = _csv_value(e[m]["mean"]), _csv_value(e[m]["spread"])
        out.append(r)
    return out


def write_csv(table: list, path: Path) -> None:
    """Write ``candidates.csv`` at ``path`` (temporary name + rename)."""
    f = io.StringIO(newline="")
    w = csv.DictWriter(f, fieldnames=csv_columns())
    w.writeheader()
    w.writerows(csv_rows(table))
    files.write_atomic(path, f.getvalue(), mode=None)


def pareto_front(points: list) -> list:
    """Indices of the non-dominated points ``(x, y)`` (both lower is better), sorted by x."""
    front = [i for i, (x, y) in enumerate(points)
             if not any((x2 <= x and y2 <= y) and (x2 < x or y2 < y) for x2, y2 in points)]
    return sorted(front, key=lambda i: points[i])


def figure_png(table: list, rec: dict) -> str:
    """Base64 PNG: mean a_w against mean VDV per candidate, ± the seed spread, end-stop impacts marked,
    the Pareto front of the candidates that finished, the winner circled ('' when nothing finished)."""
    done = [e for e in table if e["a_w_mps2"]["mean"] is not None and e["vdv_mps175"]["mean"] is not None]
    if not done:
        return ""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"ps": "tab:red", "ps_qzss": "tab:orange", "sas": "tab:blue", "sas_qzss": "tab:green"}
    markers = {"passive": "s", "baseline": "D", "fuzzy": "o"}
    fig, ax = plt.subplots(figsize=(10, 5))
    for n, e in enumerate(done, 1):   # numbered on the plot, named in the legend
        x, y = e["a_w_mps2"]["mean"], e["vdv_mps175"]["mean"]
        imp = e["end_stop_impacts"]["mean"] or 0.0
        label = (f"{n}: {e['seat']}, {e['spec'] if e['fcl'] else 'passive'}"
                 + (" (float controller)" if e["controller"] == "float" else "")
                 + (f", {imp:.1f} end-stop impacts per seed" if imp > 0 else ""))
        ax.errorbar(x, y, xerr=e["a_w_mps2"]["spread"], yerr=e["vdv_mps175"]["spread"], fmt=markers[e["role"]],
                    color=colours.get(e["seat"], "k"), ms=6, capsize=3, label=label)
        if imp > 0:
            ax.plot(x, y, "x", color="k", ms=12, mew=2)
        ax.annotate(str(n), (x, y), textcoords="offset points", xytext=(5, 3), fontsize=8)
    pts = [(e["a_w_mps2"]["mean"], e["vdv_mps175"]["mean"]) for e in done]
    front = pareto_front(pts)
    ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "--", color="grey", lw=1,
            label="Pareto front (lower a_w and VDV)")
    win = next((e for e in done if e["key"] == rec.get("winner")), None)
    if win:
        ax.plot(win["a_w_mps2"]["mean"], win["vdv_mps175"]["mean"], "o", ms=16, mfc="none", mec="k",
                label=f"recommended: {win['key']}")
    ax.plot([], [], "x", color="k", ms=8, mew=2, label="end-stop impacts (constraint)")
    ax.set(xlabel="mean a_w over the envelope (m/s², ISO 2631-1 Wk)", ylabel="mean VDV over the envelope (m/s^1.75)",
           title="Candidates on the calibrated roller: a_w against VDV (± seed spread)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode()


def _cell(d: dict, fmt: str, scale: float = 1.0) -> str:
    if d.get("mean") is None:
        return "n/a"
    return f"{d['mean'] * scale:{fmt}} ± {d['spread'] * scale:{fmt}}"


HEADER = ["seat", "controller", "spec (SpecHash)", "mean a_w (m/s²)", "mean VDV (m/s^1.75)", "crest factor",
          "governs", "ISO 2631-5 D_z max (m/s²)", "max travel (mm)", "end-stop impacts (sum)", "runs ok"]
HOURS_HEADER = ["seat", "controller", "spec", "to A(8) action 0.5 m/s² (h)", "to A(8) limit 1.15 m/s² (h)",
                "to VDV action 9.1 m/s^1.75 (h)", "to VDV limit 21 m/s^1.75 (h)", f"A(8), {rc.DAY_H:g} h day (m/s²)",
                f"VDV, {rc.DAY_H:g} h day (m/s^1.75)", f"{rc.DAY_H:g} h day",
                "ISO 2631-5 R male / female (no limit)"]


def _spec_cell(e: dict) -> str:
    if e["spec_hash"] is None:
        return e["spec"]
    return f"{e['spec']} (0x{e['spec_hash']:04X})"


GOVERNS = {"a_w": "a_w", "vdv": "VDV"}


def table_rows(table: list) -> list:
    """Rows (strings) of the recommendation table, :data:`HEADER`."""
    return [[e["seat"], e["controller"], _spec_cell(e), _cell(e["a_w_mps2"], ".3f"), _cell(e["vdv_mps175"], ".2f"),
             _cell(e["crest_factor"], ".1f"), GOVERNS.get(e["governing"], "n/a"), _cell(e["iso2631_5_dz_mps2"], ".3f"),
             _cell(e["max_travel_m"], ".1f", 1e3), _cell(e["end_stop_impacts"], ".1f"),
             f"{e['runs'] - e['failed']}/{e['runs']}"] for e in table]


def _day_verdict(e: dict) -> str:
    """Whether an 8 h day stays below the action values (the least of the hours to action)."""
    h = [e[k]["mean"] for k in ("hours_to_action_a8_h", "hours_to_action_vdv_h")]
    if any(v is None for v in h):
        return "n/a"
    return "below both action values" if min(h) >= rc.DAY_H else f"action value reached after {min(h):.2f} h"


def hours_rows(table: list) -> list:
    """Rows (strings) of the exposure table, :data:`HOURS_HEADER`."""
    return [[e["seat"], e["controller"], e["spec"]] + [_cell(e[k], ".2f") for k in rc.HOURS]
            + [_cell(e["a8_day_mps2"], ".2f"), _cell(e["vdv_day_mps175"], ".1f"), _day_verdict(e),
               f"{_cell(e['iso2631_5_risk_R_male'], '.2f')} / {_cell(e['iso2631_5_risk_R_female'], '.2f')}"]
            for e in table]


def _career_text() -> str:
    exposure = rc.exposure_module()
    return "of a working life " + exposure.DEFAULT_CAREER.text() if exposure is not None else ""


def method_text(quick: bool, duration_s: float, seeds=rc.SEEDS) -> str:
    """One paragraph: what was run (profile, grid, seeds, controller path) and the rule."""
    pts = rc.grid_points(quick)
    return (f"Profile `{rc.PROFILE}` (plant_sim/config/calibrated_roller.toml), Fig. 10 grids: "
            f"{sum(1 for p in pts if p[1] == rc.PAPER_SPEED_MPS)} driver masses at {rc.PAPER_SPEED_MPS} m/s and "
            f"{sum(1 for p in pts if p[0] == rc.PAPER_MASS_KG and p[1] != rc.PAPER_SPEED_MPS)} further speeds at "
            f"{rc.PAPER_MASS_KG:g} kg, {duration_s:g} s runs, road seeds {', '.join(map(str, seeds))}. "
            "Per seed over the grid: mean a_w, VDV, crest factor, MTVV; maximum travel and ISO 2631-5 D_z; sum of "
            "the end-stop impacts; least exposure hours (2002/44/EC, the worst point limits the day); each ± the "
            "sample standard deviation over the seeds. Rule tables run as their fixed-point firmware "
            "(`--controller firmware` of the candidate's build; `float` in the controller column: the plant's "
            "exact controller with the FCL's spec, no firmware build). The rule: eligible are the candidates whose "
            "runs all finished with no more end-stop impacts than ps; ISO 2631-1 §6.3.3 decides per run whether "
            "a_w or VDV governs; when VDV governs any eligible candidate all are ranked by mean VDV, otherwise by "
            "mean a_w; the lowest wins. Action and limit values (2002/44/EC Art. 3, whole-body): A(8) 0.5 and "
            "1.15 m/s²; VDV 9.1 and 21 m/s^1.75. ISO 2631-5:2018 Annex C's risk factor R: the worst point's D_z "
            f"as the dose of every {rc.DAY_H:g} h day {_career_text()}; the standard sets no limit on it (its "
            "Table C.2: R 0.72 / 1.42 / 2.17 male, 0.52 / 0.87 / 1.20 female at 10 / 50 / 90 % probability of "
            "lumbar injury; the Annex C constants from the public description in phonometry 3.3.0, REFERENCE.md).")


def md_table(header: list, rows: list) -> list:
    """The lines of a Markdown table: the header, the rule, one line per row (cells as they are)."""
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + ["| " + " | ".join(r) + " |" for r in rows]


def paper_point(rows: list, index: list, cands: list) -> list:
    """Each candidate at the paper's operating point (85 kg, 1.67 m/s) of the calibrated profile, next to the
    paper: mean over the seeds of a_w (m/s^2), the 0.5-4 Hz seat-PSD peak ((m/s^2)^2/Hz) and its frequency (Hz),
    the a_w reduction against ``ps`` (%), and the paper's Tab. 7 PSD peak and a_w reduction of that seat."""
    pt = (rc.PAPER_MASS_KG, rc.PAPER_SPEED_MPS)
    vals: dict = {}
    for row, (key, point, _seed) in zip(rows, index):
        if point == pt and row.get("status") == "ok":
            vals.setdefault(key, []).append(row)
    base = statistics.fmean(r["a_w_mps2"] for r in vals["ps"]) if vals.get("ps") else None
    out = []
    for c in cands:
        rs = vals.get(c["key"], [])
        aw = statistics.fmean(r["a_w_mps2"] for r in rs) if rs else None
        out.append({"key": c["key"], "seat": c["seat"], "table": c["spec"] if c["fcl"] else "passive",
                    "runs_ok": len(rs), "a_w_mps2": aw,
                    "psd_peak_m2ps3": statistics.fmean(r["psd_peak_m2ps3"] for r in rs) if rs else None,
                    "psd_peak_hz": statistics.fmean(r["psd_peak_hz"] for r in rs) if rs else None,
                    "a_w_reduction_pct": 100.0 * (base - aw) / base if base and aw is not None else None,
                    "paper_psd_peak_m2ps3": PAPER["psd_peak_m2ps3"].get(c["seat"]),
                    "paper_a_w_reduction_pct": PAPER["a_w_reduction_pct"].get(c["seat"], 0.0 if c["seat"] == "ps"
                                                                              else None)})
    return out


def _paper_point_md(pp: list) -> list:
    def f(v, fmt):
        return "-" if v is None else f"{v:{fmt}}"

    def pct(v):
        return "-" if v is None else rc._signed(v) + " %"

    L = ["| seat | controller | a_w (m/s²) | a_w reduction vs ps | paper's reduction vs ps | PSD peak ((m/s²)²/Hz) "
         f"| at (Hz) | paper PSD peak (at {PAPER['psd_peak_hz']:g} Hz) |", "|---|---|---|---|---|---|---|---|"]
    for e in pp:  # reductions as everywhere in the reports: 100 (ps - x) / ps, positive = lower than ps
        L.append(f"| {e['seat']} | {e['table']} | {f(e['a_w_mps2'], '.3f')} | {pct(e['a_w_reduction_pct'])} | "
                 f"{pct(e['paper_a_w_reduction_pct'])} | {f(e['psd_peak_m2ps3'], '.3f')} | {f(e['psd_peak_hz'], '.2f')} | "
                 f"{f(e['paper_psd_peak_m2ps3'], '.3f')} |")
    return L


def markdown(rec: dict, table: list, quick: bool, duration_s: float, pp: list | None = None) -> str:
    """``recommendation.md``: the headline, the baselines verdict, the table, the exposure hours, the method."""
    L = [f"# Recommendation ({rc.PROFILE} profile)", ""]
    if quick:
        L += ["**Quick mode: short runs, 3 masses + 3 speeds — indicative only.**", ""]
    L += [f"**{rec['sentence']}**", ""] + [f"- {v['sentence']}" for v in rec.get("baselines", [])]
    L += ([f"- {rec['reason_detail']}"] if rec.get("reason_detail") else []) + [""]
    L += ["Figure: `index.html` (a_w against VDV per candidate). Every value: mean ± seed spread; the per-candidate "
          "numbers with their `_sd` columns: `calibrated/candidates.csv`.", ""]
    L += md_table(HEADER, table_rows(table)) + [""]
    L += ["## Exposure: the hours of operation until the 2002/44/EC action and limit values", "",
          "The least over the envelope of each seed, mean ± seed spread; VDV extrapolated from the run's "
          f"record length (vdv_duration_s); A(8) and VDV of that worst point for a day of {rc.DAY_H:g} h.", ""]
    L += md_table(HOURS_HEADER, hours_rows(table)) + ["", method_text(quick, duration_s), ""]
    flagged = [e for e in table if e["note"]]
    if flagged:
        L += ["Notes: " + "; ".join(f"{e['key']}: {e['note']}" for e in flagged) + ".", ""]
    if pp and any(e["runs_ok"] for e in pp):
        L += ["## The paper's operating point on the calibrated plant", "",
              f"85 kg, 1.67 m/s, mean over the road seeds of the {duration_s:g} s runs above; the paper's "
              "values (Tab. 7, its a_w reductions) beside them. The PS+QZSS peak is the calibration's measured "
              "target; the other seats are predictions the calibration did not use. Reductions are "
              "100 (ps - x) / ps in %: positive = lower than the passive seat ps (the paper's convention).", ""] \
            + _paper_point_md(pp) + [""]
    L += ["Reproduce: `./tools/experiment" + (" --quick" if quick else "") + "` (this file: "
          "`out/experiment/recommendation.md`; the tuned tables: `tools/optimize "
          "analysis/src/seat_toolkit/experiment/specs/optimize_calibrated_<seat>.toml`).", ""]
    return "\n".join(L)


def _code_spans(text: str) -> str:
    """Escaped HTML of a Markdown sentence whose only markup is `code` spans."""
    parts = text.split("`")
    return "".join(f"<code>{html.escape(p)}</code>" if i % 2 else html.escape(p) for i, p in enumerate(parts))


def html_table(header: list, rows: list) -> str:
    """The one HTML table of the experiment's ``index.html``: a header row, then one row per list of cells
    (each cell ``str()``-ed and escaped)."""
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def bench_section_html(rec: dict | None) -> str:
    """The bench's part of ``index.html``'s recommendation section ('' without a bench): its headline, the
    agreement, the ranking (:func:`seat_toolkit.experiment.bench_step.ranking_rows`)."""
    b = (rec or {}).get("bench")
    if not b:
        return ""
    table = html_table(bench_step.RANKING_HEADER, bench_step.ranking_rows(b["ranking"]))
    return (f'<h3 id="bench">The seat bench ({html.escape(b["input"])})</h3><p><strong>{html.escape(b["sentence"])}'
            f"</strong></p><p>{html.escape(b['disagreement'])}</p>{table}<p>The damping test, the transmissibility "
            'curves and the acceptance limits: <a href="bench/index.html">bench/index.html</a>.</p>')


def section_html(rec: dict | None) -> str:
    """The HTML section that leads ``index.html`` ('' when the experiment ran without it): the headline, the
    figure, the table, the exposure hours, the method."""
    if not rec:
        return ""
    fig = (f'<figure><img src="data:image/png;base64,{rec["figure_png"]}" alt="a_w against VDV per candidate">'
           "<figcaption>Mean a_w against mean VDV per candidate over the envelope, ± the seed spread; x: end-stop "
           "impacts; dashed: the Pareto front; circled: the recommendation.</figcaption></figure>"
           if rec.get("figure_png") else "")
    r = rec["recommendation"]
    verdicts = "".join(f"<li>{html.escape(v)}</li>" for v in [b["sentence"] for b in r.get("baselines", [])]
                       + ([r["reason_detail"]] if r.get("reason_detail") else []))
    return (f'<section id="recommendation"><h2>Recommendation</h2><p><strong>{html.escape(rec["sentence"])}'
            f"</strong></p>{fig}<ul>{verdicts}</ul>{html_table(HEADER, rec['rows'])}"
            "<h3>Exposure: hours until the 2002/44/EC action and limit values</h3>"
            f"{html_table(HOURS_HEADER, rec['hours_rows'])}<p>{_code_spans(rec['method'])} "
            "Also in <code>recommendation.md</code> and <code>calibrated/candidates.csv</code>.</p>"
            f"{bench_section_html(rec)}</section>")


def summarise(rows: list, index: list, cands: list, quick: bool, duration_s: float, exposure="auto") -> dict:
    """Everything the report needs: ``table``, ``recommendation``, ``rows`` / ``hours_rows`` (strings),
    ``method``, ``sentence``, ``figure_png``, ``paper_point``, ``markdown``."""
    table = rc.aggregate(rows, index, cands, exposure)
    rec = rc.recommend(table)
    pp = paper_point(rows, index, cands)
    return {"table": table, "recommendation": rec, "sentence": rec["sentence"], "rows": table_rows(table),
            "hours_rows": hours_rows(table), "paper_point": pp, "method": method_text(quick, duration_s),
            "figure_png": figure_png(table, rec), "markdown": markdown(rec, table, quick, duration_s, pp)}
