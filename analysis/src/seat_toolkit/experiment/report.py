"""The experiment's report: ``summary.json``, ``comparison.md`` (ours vs the paper), ``index.html``, run files.

Pure functions compute the comparison quantities (:func:`reductions`, :func:`trend`); the writers only format.
The paper's numbers come from :mod:`seat_toolkit.constants` (Sec. 3.3, Tab. 7, Fig. 10).
"""
from __future__ import annotations

import base64
import html
import io
import math
import shutil
from pathlib import Path

from seat_toolkit.constants import PAPER, SEAT_NAME, SEATS
from seat_toolkit.experiment import recommend_report

#: Short names of the model assumptions that explain a difference from the paper (text: :func:`assumptions`).
ASSUMPTION_KEYS = ("c_s", "excitation", "qzss", "controller", "a_w", "psd", "travel", "mass")


def assumptions(s: dict) -> dict:
    """The named model assumptions, each with the numbers of this run that show its effect.

    Every text names the assumption (plant_sim/MODEL.md, REFERENCE.md §1) and the
    diagnostic measured here; none of them was used to tune anything.
    """
    pp = s["paper_point"]

    def g(cfg, key):
        return (pp.get(cfg) or {}).get(key)

    cs = g("ps", "c_s_Nspm") or 120.0
    c_sas, c_sq = g("sas", "c_semi_mean_Nspm"), g("sas_qzss", "c_semi_mean_Nspm")
    floor = [g(k, "floor_a_w_mps2") for k in SEATS if g(k, "floor_a_w_mps2") is not None]
    pk_ps = g("ps", "psd_peak_m2ps3")
    f_pk = sorted({round(g(k, "psd_peak_hz"), 2) for k in SEATS if g(k, "psd_peak_hz") is not None})
    sf = {k: g(k, "seat_factor") for k in SEATS}
    stop = g("ps", "end_stop_m") or 0.0
    lim = g("ps", "defl_limit_m") or 0.15
    out = {
        "c_s": (f"Seat damping vs the seat input spectrum (MODEL.md Sec. 6, [S1] c_s = {cs:g} N*s/m read for Tab. 3's "
                f"'120 kN*s/m', REFERENCE.md §1): our seat input is dominated by 2-9 Hz (cab on its mounts 7.5-9 Hz, "
                f"frames 2.2-3.1 Hz), above the seat resonance (1.3 Hz PS, lower with QZSS), where damping raises "
                f"transmissibility. Tab. 2's rules with the 100-1500 N*s/m output command a mean C_semi of "
                f"{_f(c_sas, 0)} N*s/m (SAS) / {_f(c_sq, 0)} N*s/m (SAS + QZSS) = "
                f"{_f(c_sas / cs if c_sas else None, 1)}x the passive c_s, so the SAS transmits more than the lightly "
                f"damped passive seat. The paper's rules were tuned for its own (unknown) spectra. SEAT factors: "
                + ", ".join(f"{SEAT_NAME[k]} {_f(v, 3)}" for k, v in sf.items()) + "."),
        "excitation": (f"Excitation level (MODEL.md [R1] road Tab. 6 read as class E, sigma = 7.3 cm, waviness 2; "
                       f"[R6] contact enveloping; [G] estimated inertias and layout; [X1] eccentric moment "
                       f"m_e*e = 8.08 kg*m, not in the paper; [D4] soil renewal; [M1] cab-mount damping "
                       f"c = 218 N*s/m as printed, cab bounce zeta ~ 0.01): the cab floor reaches a_w "
                       f"{_f(min(floor) if floor else None, 2)}-{_f(max(floor) if floor else None, 2)} m/s^2 here, "
                       f"and all seat levels scale with it: our PS PSD peak is "
                       f"{_f(pk_ps / PAPER['psd_peak_m2ps3']['ps'] if pk_ps else None, 1)}x the paper's {PAPER['psd_peak_m2ps3']['ps']:g}."),
        "qzss": ("QZSS (MODEL.md [S3], [S6]): the geometry of Tab. 3 (b = 0.2444 m, c = 0.1784 m, Z0 = 0.1735 m) "
                 "with k_n = alpha*k_s/2 only about halves the stiffness at the design point - it is not "
                 "quasi-zero - so the QZSS gain is smaller than the paper's."),
        "controller": ("Controller inputs (MODEL.md [A], firmware/app): 'float' uses the true deflection and rate "
                       "(the paper's idealised controller); the firmware gets 1 um-quantised deflection frames, "
                       "derives ec with a 20 Hz first-order differentiator (~8 ms lag), outputs Q12.4 and starts "
                       "with 50 ms of its 800 N*s/m failsafe: see the firmware-vs-float table."),
        "a_w": ("Weighting: our a_w applies ISO 2631-1 Wk (REFERENCE.md §3); the paper's Eq. 17 is the unweighted RMS. "
                "Both are tabulated; the reductions differ between them."),
        "psd": (f"PSD estimate: Welch with 0.1 Hz resolution over the whole record (seat_toolkit.analysis.spectral). Our 0.5-4 Hz "
                f"peaks sit at {', '.join(f'{v:g}' for v in f_pk)} Hz for the seats, i.e. a common vehicle mode "
                f"(frames' pitch/bounce, MODEL.md Sec. 6) passed through, like the paper's single {PAPER['psd_peak_hz']:g} Hz for all "
                f"four seats; the mode frequency follows the estimated inertias [G]."),
        "travel": (("Seat travel: " + (f"end stops at +-{stop:g} m (seat.end_stop_m)" if stop else
                    "no end stops (seat.end_stop_m = 0, as in the paper's model)") +
                    f"; a run whose seat deflection leaves +-{lim:g} m (seat.defl_limit_m; the QZSS geometry ends at "
                    f"0.178 m) stops as diverged (exit 3) and is reported as failed, not clipped. The paper's seat "
                    f"had travel in reserve up to 5 m/s; max |deflection| at the paper point here: "
                    + ", ".join(f"{SEAT_NAME[k]} {_f(g(k, 'defl_max_abs_m'), 3)} m" for k in SEATS) + ".")),
        "mass": ("Driver mass (MODEL.md [S6]): the weight adjustment (seat.weight_adjust = true, a k_s preload) puts "
                 "every driver at the QZSS design point Z0, so the quasi-zero region follows the driver and "
                 "a_w(m_s) reflects the mass ratio; without it lighter/heavier drivers would sit off the design point."),
    }
    # '*' would be Markdown emphasis in comparison.md: products and units are written with a middle dot
    return {k: v.replace("*", "·") for k, v in out.items()}


def _f(v, d=3, suffix=""):
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{d}f}{suffix}"


def json_safe(x):
    """``x`` with every NaN/inf float replaced by None (strict JSON), recursively."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    return x


def reductions(values: dict, base: str = "ps") -> dict:
    """Percentage reduction of each entry vs ``values[base]``: 100*(base - x)/base."""
    b = values.get(base)
    return {k: (100.0 * (b - v) / b if b and v is not None and not math.isnan(v) else None)
            for k, v in values.items() if k != base}


def trend(x, y) -> dict:
    """Least-squares slope of y(x), the share of consecutive steps in the slope's direction, and a word.

    ``direction`` is ``rises`` / ``falls`` when the slope's sign holds for >= 2/3 of the steps, else ``mixed``.
    """
    import numpy as np

    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if len(x) < 2:
        return {"slope": None, "monotone_share": None, "direction": "n/a"}
    order = np.argsort(x)
    x, y = x[order], y[order]
    slope = float(np.polyfit(x, y, 1)[0])
    d = np.sign(np.diff(y))
    share = float(np.mean(d == np.sign(slope))) if slope != 0 else 0.0
    direction = ("rises" if slope > 0 else "falls") if share >= 2 / 3 else "mixed"
    return {"slope": slope, "monotone_share": share, "direction": direction}


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode()


def _plots(cols: dict, pp: dict, sweeps: dict) -> dict:
    """Base64 PNGs: time series, PSD overlay (Fig. 9 style), a_w bars (Fig. 8b), Fig. 10 sweeps."""
    from seat_toolkit.analysis import metrics as metrics_mod

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from seat_toolkit.analysis import spectral

    out = {}
    colours = {"ps": "tab:red", "sas": "tab:blue", "ps_qzss": "tab:orange", "sas_qzss": "tab:green"}
    fig, ax = plt.subplots(figsize=(9, 3.6))
    for s in SEATS:
        if s in cols:
            t = cols[s]["t_s"]
            m = (t >= t[-1] - 10.0)
            ax.plot(t[m], cols[s]["seat_acc_mps2"][m], lw=0.6, label=SEAT_NAME[s], color=colours[s])
    ax.set(xlabel="t (s)", ylabel="seat acceleration (m/s²)", title="Seat acceleration, last 10 s (cf. paper Fig. 8a)")
    ax.legend(ncol=4, fontsize=8)
    out["time"] = _png(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    for s in SEATS:
        if s in cols:
            c = cols[s]
            fs = metrics_mod.sample_rate_hz(c["t_s"])
            f, p = spectral.psd(c["seat_acc_mps2"], fs, resolution_hz=max(0.1, fs / len(c["t_s"])))
            m = (f > 0) & (f <= 50)
            ax.loglog(f[m], p[m], lw=0.9, label=f"{SEAT_NAME[s]} (ours)", color=colours[s])
            ax.plot([PAPER["psd_peak_hz"]], [PAPER["psd_peak_m2ps3"][s]], "x", ms=9, color=colours[s])
    ax.axvspan(0.5, 4.0, color="grey", alpha=0.15, label="0.5-4 Hz")
    ax.set(xlabel="f (Hz)", ylabel="PSD ((m/s²)²/Hz)", title="Seat-acceleration PSD (x: paper Tab. 7 peaks)")
    ax.legend(fontsize=8)
    out["psd"] = _png(fig)

    fig, ax = plt.subplots(figsize=(7, 3.6))
    names = [s for s in SEATS if (pp.get(s) or {}).get("a_w_mps2") is not None]
    vals = [pp[s]["a_w_mps2"] for s in names]
    ax.bar([SEAT_NAME[s] for s in names], vals, color=[colours[s] for s in names])
    for i, v in enumerate(vals):
        ax.text(i, v, f"{v:.3f}", ha="center", va="bottom", fontsize=8)
    ax.set(ylabel="a_w (m/s²)", title="Seat a_w (ISO 2631-1 Wk), paper point (cf. paper Fig. 8b)")
    out["aw"] = _png(fig)

    for name, xkey, xlabel in (("fig10_mass", "driver_mass", "driver mass (kg)"), ("fig10_speed", "speed", "speed (m/s)")):
        sw = sweeps.get(name)
        if not sw:
            continue
        fig, ax = plt.subplots(figsize=(6, 3.8))
        failed_label = "run failed (no a_w)"
        for s in SEATS:
            d = sw["seats"].get(s)
            if d:
                y = [math.nan if v is None else v for v in d["a_w_mps2"]]
                ax.plot(d["x"], y, "o-", label=SEAT_NAME[s], color=colours[s], ms=4)
                xf = [x for x, v in zip(d["x"], d["a_w_mps2"]) if v is None]
                if xf:   # on the x axis, so a line that stops says why
                    ax.plot(xf, [0.03 + 0.05 * SEATS.index(s)] * len(xf), "x", color=colours[s], ms=9, mew=2,
                            clip_on=False, transform=ax.get_xaxis_transform(), label=failed_label)
                    failed_label = "_nolegend_"
        ax.set(xlabel=xlabel, ylabel="a_w (m/s²)", title=f"Paper Fig. 10({'a' if xkey == 'driver_mass' else 'b'}): a_w vs {xlabel.split(' (')[0]}")
        ax.legend(fontsize=8)
        out[name] = _png(fig)
    return out


def _sweep_summary(rows: list, xkey: str) -> dict:
    seats = {}
    for s in SEATS:
        rr = sorted((r for r in rows if r.get("seat") == s), key=lambda r: r.get(xkey, 0))
        if not rr:
            continue
        x = [r[xkey] for r in rr]
        y = [r.get("a_w_mps2") if r.get("status") == "ok" else None for r in rr]
        seats[s] = {"x": x, "a_w_mps2": y, "travel_m": [r.get("defl_max_abs_m") for r in rr],
                    "trend": trend(x, [math.nan if v is None else v for v in y])}
    # is SAS+QZSS the lowest at every x?
    lowest = None
    if "sas_qzss" in seats and len(seats) == 4:
        lowest = all(
            seats["sas_qzss"]["a_w_mps2"][i] is not None and
            all(seats[s]["a_w_mps2"][i] is not None and seats["sas_qzss"]["a_w_mps2"][i] <= seats[s]["a_w_mps2"][i]
                for s in SEATS)
            for i in range(len(seats["sas_qzss"]["x"])))
    failed = [r.get("label") for r in rows if r.get("status") != "ok"]
    return {"x": xkey, "seats": seats, "sas_qzss_lowest_everywhere": lowest, "failed": failed}


SWEEP_NAME = {"fig10_mass": "Fig. 10(a), driver mass", "fig10_speed": "Fig. 10(b), speed"}


def _yes_no(v) -> str:
    return "n/a" if v is None else ("yes" if v else "no")


def comparison_md(s: dict) -> str:
    """The side-by-side table of our values and the paper's, each difference with its named assumption."""
    pp, red, redf, pk, pkr = (s["paper_point"], s["a_w_reduction_pct"], s["a_w_reduction_pct_float"],
                              s["psd_peak"], s["psd_reduction_pct"])
    m = s["meta"]
    path = {"lcm": "firmware over SIL (LCM lockstep)", "vcan": "firmware over SIL (SocketCAN vcan0)",
            "fast": "firmware in-process (--controller firmware)"}[m["mode"]]
    L = [f"# Ours vs the paper (Nguyen, Zhang & Zhou 2023)", "",
         f"Paper operating point (Tab. 3-6: v0 = 1.67 m/s, f = 28 Hz, m_s = 85 kg, paper road), {m['duration_s']:g} s "
         f"per run, seed {m['seed']}; SAS seats: {path}; 'float' = the paper's idealised controller (exact "
         f"double-precision fuzzy, true deflection and rate). No parameter was tuned to match the paper."
         + (" **Quick mode: short runs, coarse sweeps — indicative only.**" if m["quick"] else "")
         + " Every reduction is 100 (PS - x) / PS in %: positive = lower than the passive seat (the paper's "
           "convention), negative = higher.", "",
         "## Seat a_w reduction vs the passive seat (paper Sec. 3.2)", "",
         "| seat | a_w ours (m/s², Wk) | unweighted RMS ours (m/s²) | reduction ours (firmware) | reduction ours (float) | reduction paper | explained by |",
         "|---|---|---|---|---|---|---|"]
    why_red = {"sas": "c_s, controller, a_w", "ps_qzss": "qzss, a_w", "sas_qzss": "qzss, c_s, controller"}
    for seat in SEATS:
        r = pp.get(seat) or {}
        L.append(f"| {SEAT_NAME[seat]} | {_f(r.get('a_w_mps2'), 4)} | {_f(r.get('rms_mps2'), 4)} | "
                 f"{_f(red.get(seat), 1, ' %') if seat != 'ps' else '-'} | {_f(redf.get(seat), 1, ' %') if seat != 'ps' else '-'} | "
                 f"{_f(PAPER['a_w_reduction_pct'].get(seat), 1, ' %') if seat != 'ps' else '-'} | "
                 f"{why_red.get(seat, 'excitation')} |")
    L += ["", "Unweighted-RMS reductions (the paper's Eq. 17 as printed): " + ", ".join(
        f"{SEAT_NAME[k]} {_f(v, 1, ' %')}" for k, v in s["rms_reduction_pct"].items()) + ".", "",
          "## Maximum seat-acceleration PSD in 0.5-4 Hz (paper Tab. 7)", "",
          "| seat | peak ours ((m/s²)²/Hz) | at f ours (Hz) | peak paper | at f paper (Hz) | reduction ours | reduction paper | explained by |",
          "|---|---|---|---|---|---|---|---|"]
    for seat in SEATS:
        r = pk.get(seat) or {}
        L.append(f"| {SEAT_NAME[seat]} | {_f(r.get('psd_peak_m2ps3'), 4)} | {_f(r.get('psd_peak_hz'), 2)} | "
                 f"{PAPER['psd_peak_m2ps3'][seat]:.3f} | {PAPER['psd_peak_hz']:.3f} | "
                 f"{_f(pkr.get(seat), 1, ' %') if seat != 'ps' else '-'} | "
                 f"{_f(PAPER['psd_reduction_pct'].get(seat), 1, ' %') if seat != 'ps' else '-'} | excitation, psd |")
    L += ["", "## Fig. 10 trends", "", "| sweep | seat | a_w range ours (m/s²) | trend ours | slope ours | paper | explained by |",
          "|---|---|---|---|---|---|---|"]
    for name, unit in (("fig10_mass", "m/s² per kg"), ("fig10_speed", "m/s² per m/s")):
        sw = s["sweeps"].get(name)
        if not sw:
            continue
        for seat, d in sw["seats"].items():
            ys = [v for v in d["a_w_mps2"] if v is not None]
            rng = f"{min(ys):.4f} - {max(ys):.4f}" if ys else "n/a"
            nfail = len(d["a_w_mps2"]) - len(ys)
            if nfail:
                rng += f" ({nfail} of {len(d['a_w_mps2'])} runs failed: " + ", ".join(
                    f"{x:g}" for x, v in zip(d["x"], d["a_w_mps2"]) if v is None) + ")"
            paper = ("falls" if seat != "sas" else "(not stated)") if name == "fig10_mass" else "rises"
            why = ["travel"] if nfail else []
            why += ["mass"] if name == "fig10_mass" else ["excitation"]
            L.append(f"| {SWEEP_NAME.get(name, name)} | {SEAT_NAME[seat]} | {rng} | {d['trend']['direction']} "
                     f"({_f(d['trend']['monotone_share'], 2)} of steps) | {_f(d['trend']['slope'], 5)} {unit} | {paper} | "
                     f"{', '.join(why)} |")
        L.append(f"| {SWEEP_NAME.get(name, name)} | SAS + QZSS lowest at every point | "
                 f"{_yes_no(sw['sas_qzss_lowest_everywhere'])} | | | yes | c_s |")
    L += ["", "## Firmware vs the idealised controller", "",
          "| seat | a_w firmware | a_w float | difference |", "|---|---|---|---|"]
    for seat, d in s["firmware_vs_float"].items():
        L.append(f"| {SEAT_NAME[seat]} | {_f(d['firmware'], 4)} | {_f(d['float'], 4)} | {_f(d['diff_pct'], 2, ' %')} |")
    sil = [(k, r) for k, r in pp.items() if r and r.get("sil_bus")]
    if sil:
        L += ["", "SIL runs: " + "; ".join(
            f"{SEAT_NAME.get(k, k)} over {r['sil_bus']} ({r.get('sil_path')}), {r.get('sil_rtf')}x real time, "
            f"{r.get('sil_misses')} missed answers, seat acceleration bit-identical to the in-process firmware "
            f"run: {_yes_no(r.get('sil_bit_identical'))}" for k, r in sil) + "."]
    L += ["", "## Named model assumptions (the 'explained by' column)", ""]
    for k, v in s["assumptions"].items():
        L.append(f"- **{k}** — {v}")
    L += ["", "Details of every assumption: `plant_sim/MODEL.md`; checked facts: `REFERENCE.md`."]
    nf = sum(len(sw.get("failed", [])) for sw in s["sweeps"].values())
    if nf:
        L += ["", f"{nf} sweep runs failed (errors in summary.json and sweeps/*.csv); the trends above use the others."]
    if m.get("sil_note"):
        L += ["", f"Note: {m['sil_note']}."]
    return "\n".join(L) + "\n"


#: Human captions of the plots (keys of :func:`_plots`).
PLOT_CAPTIONS = {
    "time": "Seat vertical acceleration (unweighted) over the last 10 s of each run at the paper's operating point "
            "(cf. the paper's Fig. 8a).",
    "psd": "Power spectral density of the seat acceleration (Welch, 0.1 Hz resolution); shaded: the 0.5-4 Hz band "
           f"of the paper's Tab. 7; crosses: the paper's peaks at {PAPER['psd_peak_hz']:g} Hz.",
    "aw": "Seat a_w (ISO 2631-1 Wk-weighted RMS) of each seat at the paper's operating point (cf. the paper's "
          "Fig. 8b).",
    "fig10_mass": "Seat a_w vs the driver mass at the paper's speed (cf. the paper's Fig. 10(a)); a cross on the "
                  "x axis marks a run that failed (no a_w).",
    "fig10_speed": "Seat a_w vs the driving speed at the paper's driver mass (cf. the paper's Fig. 10(b)); a cross on "
                   "the x axis marks a run that failed (no a_w: the seat left its travel limit).",
}
#: Columns of the paper-point table: key, header (unit), decimals.
POINT_COLUMNS = [
    ("a_w_mps2", "a_w (Wk) m/s²", 3), ("rms_mps2", "RMS unweighted m/s²", 3), ("vdv_mps175", "VDV m/s^1.75", 3),
    ("mtvv_mps2", "MTVV m/s²", 3), ("crest_factor", "crest factor", 2), ("psd_peak_m2ps3", "PSD peak 0.5-4 Hz (m/s²)²/Hz", 3),
    ("psd_peak_hz", "at Hz", 2), ("seat_factor", "SEAT factor", 3), ("defl_max_abs_m", "max |seat deflection| m", 4),
    ("c_semi_mean_Nspm", "mean C_semi N·s/m", 1), ("wall_s", "run time s", 2),
]
CONFIG_NAME = {"ps": "PS", "sas": "SAS (firmware)", "ps_qzss": "PS + QZSS", "sas_qzss": "SAS + QZSS (firmware)",
               "sas_float": "SAS (idealised float controller)",
               "sas_qzss_float": "SAS + QZSS (idealised float controller)"}
PASSIVE = ("ps", "ps_qzss")
TIMING_NAMES = {"paper_point_s": "paper operating point (all seats)", "fig10_mass_s": "Fig. 10(a) sweep (driver mass)",
                "fig10_speed_s": "Fig. 10(b) sweep (speed)", "firmware_builds_s": "firmware builds of the candidates (cached)",
                "recommendation_s": "recommendation runs", "report_s": "report", "experiment_total_s": "total"}
_CSS = ("body{font-family:sans-serif;max-width:1150px;margin:1em auto;color:#222}"
        "table{border-collapse:collapse;font-size:13px;margin:6px 0}td,th{border:1px solid #bbb;padding:3px 6px;"
        "text-align:right}th{background:#eef}td:first-child,th:first-child{text-align:left}"
        "figure{margin:14px 0}figcaption{font-size:13px;color:#444;max-width:900px}img{max-width:100%}")


def _point_table(pp: dict) -> str:
    rows = []
    for k, r in pp.items():
        if not r:
            continue
        cells = [CONFIG_NAME.get(k, k)]
        for key, _, nd in POINT_COLUMNS:
            v = r.get(key)
            if key == "c_semi_mean_Nspm" and k in PASSIVE:
                cells.append("n/a (passive)")
            elif r.get("status", "ok") != "ok" and key != "wall_s":
                cells.append("failed")
            else:
                cells.append(_f(float(v), nd) if isinstance(v, (int, float)) and not isinstance(v, bool) else "n/a")
        rows.append(cells)
    return recommend_report.html_table(["seat"] + [h for _, h, _ in POINT_COLUMNS], rows)


def _comparison_html(comparison: str) -> str:
    """The comparison (Markdown) as HTML (python-markdown, tables), headings one level down."""
    import markdown

    text = "\n".join("#" + ln if ln.startswith("#") else ln for ln in comparison.splitlines())
    return markdown.markdown(text, extensions=["tables"], output_format="html")


def page_sections(s: dict, plots: dict, comparison: str) -> list:
    """The page as ``(section title, HTML body)`` pairs, in order (a new section is one more pair)."""
    m = s["meta"]
    intro = (f"<p>Plant <code>{html.escape(m['plant'])}</code> (sha256 {m['plant_sha256'][:12]}), git "
             f"{html.escape(m['git'])}; seats sas/sas_qzss: {html.escape(m['mode'])}; {m['duration_s']:g} s per run"
             f"{'; <b>quick mode: short runs, coarse sweeps, indicative only</b>' if m['quick'] else ''}. "
             "Run files: <code>runs/</code>, sweep tables: <code>sweeps/</code>, all numbers: "
             "<code>summary.json</code>, the comparison as Markdown: <code>comparison.md</code>.</p>")
    figs = "".join(
        f'<figure><img src="data:image/png;base64,{v}" alt="{html.escape(PLOT_CAPTIONS[k])}">'
        f"<figcaption>Figure {i}. {html.escape(PLOT_CAPTIONS[k])}</figcaption></figure>"
        for i, (k, v) in enumerate(plots.items(), 1))
    t = s.get("timings_s", {})
    timing_rows = [[TIMING_NAMES.get(k, k.removesuffix("_s").replace("_", " ")), _f(float(v), 1)]
                   for k, v in t.items() if isinstance(v, (int, float))]
    return [
        ("", recommend_report.section_html(s.get("recommendation"))),  # the answer first: which seat, which table
        ("Paper reproduction", "<p>The paper-literal profile (<code>paper</code>): the paper's operating point and "
                               "its Fig. 10 sweeps, compared with the paper.</p>"),
        ("", intro),
        ("Paper operating point", _point_table(s["paper_point"])),
        ("Plots", figs),
        ("", _comparison_html(comparison)),        # its own heading: "Ours vs the paper"
        ("Timings", recommend_report.html_table(["step", "wall time s"], timing_rows) if timing_rows else "<p>n/a</p>"),
    ]


def index_html(s: dict, plots: dict, comparison: str) -> str:
    """A self-contained HTML page (plots embedded as PNG) from :func:`page_sections`."""
    body = "\n".join((f"<h2>{html.escape(title)}</h2>\n" if title else "") + part
                      for title, part in page_sections(s, plots, comparison))
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Seat-suspension experiment</title>"
            f"<style>{_CSS}</style></head><body>\n<h1>Seat-suspension experiment</h1>\n{body}\n</body></html>\n")


def write_report(out: Path, by_config: dict, sweep_rows: dict, meta: dict, timings: dict, work: Path,
                 recommendation: dict | None = None) -> dict:
    """Write run files, sweep tables, ``comparison.md`` and ``index.html`` into ``out``; return the summary dict.
    ``recommendation`` (:func:`seat_toolkit.experiment.recommend_report.summarise`) leads ``index.html`` and goes into the summary."""
    from seat_toolkit.analysis import metrics as metrics_mod

    runs_dir = out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    cols, pp = {}, {}
    for name, row in by_config.items():
        pp[name] = {k: v for k, v in row.items() if k not in ("csv",)}
        if row.get("csv") and Path(row["csv"]).exists():
            src = Path(row["csv"]).parent
            dst = runs_dir / name
            shutil.copytree(src, dst)
            pp[name]["run_dir"] = f"runs/{name}"
            base = name if "_float" in name else name
            if base in SEATS:
                cols[base] = metrics_mod.read_columns(dst / "plant.csv")
    sweeps_dir = out / "sweeps"
    sweeps_dir.mkdir(exist_ok=True)
    for name in sweep_rows:
        for f in ("results.csv", "results.parquet"):
            if (work / name / f).exists():
                shutil.copy2(work / name / f, sweeps_dir / f"{name}.{f.split('.')[1]}")
    aw = {k: (pp.get(k) or {}).get("a_w_mps2") for k in SEATS}
    awf = {"ps": aw["ps"], "sas": (pp.get("sas_float") or {}).get("a_w_mps2"),
           "ps_qzss": aw["ps_qzss"], "sas_qzss": (pp.get("sas_qzss_float") or {}).get("a_w_mps2")}
    rms = {k: (pp.get(k) or {}).get("rms_mps2") for k in SEATS}
    pk = {k: {"psd_peak_m2ps3": (pp.get(k) or {}).get("psd_peak_m2ps3"), "psd_peak_hz": (pp.get(k) or {}).get("psd_peak_hz")}
          for k in SEATS}
    fvf = {}
    for s in ("sas", "sas_qzss"):
        a, b = aw.get(s), awf.get(s)
        fvf[s] = {"firmware": a, "float": b, "diff_pct": 100.0 * (a - b) / b if a is not None and b else None}
    sweeps = {name: _sweep_summary(rows, "driver_mass" if "mass" in name else "speed")
              for name, rows in sweep_rows.items()}
    summary = {
        "meta": meta,
        "paper": PAPER,
        "paper_point": pp,
        "a_w_reduction_pct": reductions(aw),
        "a_w_reduction_pct_float": reductions(awf),
        "rms_reduction_pct": reductions(rms),
        "psd_peak": pk,
        "psd_reduction_pct": reductions({k: v["psd_peak_m2ps3"] for k, v in pk.items()}),
        "firmware_vs_float": fvf,
        "sweeps": sweeps,
        "timings_s": timings,
    }
    if recommendation:
        summary["recommendation"] = {k: v for k, v in recommendation.items() if k not in ("markdown", "figure_png")}
    summary["assumptions"] = assumptions(summary)
    comp = comparison_md(summary)
    (out / "comparison.md").write_text(comp)
    plots = _plots(cols, pp, sweeps)
    page = {**summary, "recommendation": recommendation} if recommendation else summary  # with its figure
    (out / "index.html").write_text(index_html(page, plots, comp))
    return summary
