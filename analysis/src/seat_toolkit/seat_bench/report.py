"""The bench's outputs: ``bench.csv`` (:data:`seat_toolkit.seat_bench.bench.COLUMNS`), ``bench.md`` and
``index.html`` with the plots (PNG files beside them), each written under a temporary name and renamed."""
from __future__ import annotations

import csv
import html
import io
import math
from pathlib import Path

import numpy as np

from seat_toolkit.seat_bench import limits
from seat_toolkit.seat_bench.bench import COLUMNS, BenchResult
from seat_toolkit.files import write_atomic, write_with

__all__ = ["write_outputs", "seat_summary", "fmt"]

#: the files :func:`write_outputs` writes into the bench's folder (each through a temporary name and a rename)
OUTPUTS = ("bench.csv", "bench.md", "index.html", "transmissibility.png", "seat_factor.png")


def fmt(v, digits: int = 4) -> str:
    """A cell: floats to `digits` significant digits, NaN/None as empty."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)



def _csv_bytes(rows: list) -> bytes:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow(["" if (isinstance(r[c], float) and not math.isfinite(r[c])) else
                    (repr(r[c]) if isinstance(r[c], float) else r[c]) for c in COLUMNS])
    return buf.getvalue().encode()


def seat_summary(rows: list, seat_label: str) -> list:
    """Per seat × table × mass of the SEAT input: the SEAT from the a_w averaged over the repeats (ISO 10326-1)
    and the largest deviation of a repeat's seat a_w from their mean, %."""
    groups: dict = {}
    for r in rows:
        if r["input"] == seat_label:
            groups.setdefault((r["seat"], r["spec"], r["controller"], r["test_mass_kg"]), []).append(r)
    out = []
    for (seat, spec, ctrl, mass), rs in groups.items():
        aw_s = np.array([r["seat_a_w_mps2"] for r in rs])
        aw_f = np.array([r["floor_a_w_mps2"] for r in rs])
        spread = float(np.max(np.abs(aw_s - aw_s.mean())) / aw_s.mean() * 100.0) if len(rs) > 1 else math.nan
        out.append({"seat": seat, "spec": spec, "controller": ctrl, "mass_kg": mass, "runs": len(rs),
                    "seat_factor": float(aw_s.mean() / aw_f.mean()), "spread_pct": spread,
                    "impacts": sum(int(r["end_stop_impacts"] or 0) for r in rs),
                    "max_travel_m": max(r["max_travel_m"] for r in rs)})
    return out


def _plot_curves(res: BenchResult, out: Path) -> str | None:
    """transmissibility.png: |H1| and coherence per candidate, the stepped-sine points on top."""
    if not res.curves:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, axc) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for i, (key, (f, mag, coh)) in enumerate(sorted(res.curves.items())):
        color = f"C{i}"
        ax.loglog(f, mag, color=color, label=key)
        axc.semilogx(f, coh, color=color)
        if key in res.sweeps:
            fs, ts = zip(*res.sweeps[key])
            ax.plot(fs, ts, "o", color=color, ms=3)
    ax.axhline(1.0, color="k", lw=0.5)
    ax.set_ylabel("|H1| seat / floor (lines); stepped sine (dots)")
    ax.legend(fontsize=7)
    ax.set_title("Seat transmissibility, inert mass " + fmt(limits.mass_kg("inert")) + " kg")
    axc.set_ylabel("coherence")
    axc.set_xlabel("frequency, Hz")
    axc.set_ylim(0, 1.05)
    fig.tight_layout()
    try:
        write_with(out / "transmissibility.png", lambda p: fig.savefig(p, dpi=110), mode=None)
    finally:
        plt.close(fig)
    return "transmissibility.png"


def _plot_seat(summary: list, out: Path) -> str | None:
    """seat_factor.png: the SEAT per candidate and test mass."""
    if not summary:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = sorted({(s["seat"], s["spec"]) for s in summary})
    masses = sorted({s["mass_kg"] for s in summary})
    fig, ax = plt.subplots(figsize=(8, 4))
    w = 0.8 / len(masses)
    for j, m in enumerate(masses):
        vals = [next((s["seat_factor"] for s in summary if (s["seat"], s["spec"]) == k and s["mass_kg"] == m),
                     math.nan) for k in keys]
        ax.bar(np.arange(len(keys)) + j * w, vals, w, label=f"{m:g} kg")
    ax.set_xticks(np.arange(len(keys)) + w * (len(masses) - 1) / 2, [f"{a}\n{b}" for a, b in keys], fontsize=7)
    ax.set_ylabel("SEAT factor")
    ax.legend()
    fig.tight_layout()
    try:
        write_with(out / "seat_factor.png", lambda p: fig.savefig(p, dpi=110), mode=None)
    finally:
        plt.close(fig)
    return "seat_factor.png"


def _markdown(res: BenchResult, summary: list, cls: str | None, pngs: list) -> str:
    seat_lim, seat_src = limits.limit(cls, "seat") if cls else (None, "a field log: no class limit applies")
    damp_lim, damp_src = limits.limit(cls or limits.default_class(), "damping")
    tab = limits.table()
    lines = ["# Seat bench", "", f"SEAT input: {res.inputs.get('seat', {}).get('label', '')}; "
             f"class limit: {fmt(seat_lim) or 'none'} ({seat_src}).", "",
             f"Test masses: light {fmt(limits.mass_kg('light'))} kg ({tab['masses']['light']['source']}); "
             f"heavy {fmt(limits.mass_kg('heavy'))} kg ({tab['masses']['heavy']['source']}); "
             f"inert {fmt(limits.mass_kg('inert'))} kg ({tab['masses']['inert']['source']}).", "",
             f"Repeats: {tab['repeats']['source']}.", "",
             "Definitions: a_w is ISO 2631-1 Wk-weighted (the first 1 s of a SEAT run and the settling time of a "
             "sine step left out); max travel is the largest |deflection - deflection at t = 0| (the excursion "
             "from the static position); end-stop impacts and peak force are the plant's (its meta JSON). "
             "One row per run in bench.csv.", "", "## SEAT factor", "",
             "| seat | table | controller | mass, kg | runs | SEAT | repeat spread, % | verdict | end-stop impacts |"
             " max travel, m |", "|---|---|---|---|---|---|---|---|---|---|"]
    for s in sorted(summary, key=lambda s: (s["seat"], s["spec"], s["mass_kg"])):
        lines.append(f"| {s['seat']} | {s['spec']} | {s['controller']} | {fmt(s['mass_kg'])} | {s['runs']} | "
                     f"{fmt(s['seat_factor'])} | {fmt(s['spread_pct'], 2)} | {limits.verdict(s['seat_factor'], seat_lim)}"
                     f" | {s['impacts']} | {fmt(s['max_travel_m'])} |")
    d = res.inputs.get("damping", {})
    lines += ["", "## Damping test", "", f"{d.get('label', '')}, inert mass {fmt(d.get('mass_kg'))} kg. "
              f"Amplitude: {tab['damping']['source']}. {tab['damping']['semi_active_note']}. "
              f"Limit: {fmt(damp_lim) or 'none'} ({damp_src}).", "",
              "| seat | table | controller | resonance, Hz | transmissibility at resonance | verdict |"
              " end-stop impacts | peak force, N | max travel, m |", "|---|---|---|---|---|---|---|---|---|"]
    for r in res.rows:
        if r["input"] == d.get("label"):
            lines.append(f"| {r['seat']} | {r['spec']} | {r['controller']} | {fmt(r['resonance_hz'])} | "
                         f"{fmt(r['damping_transmissibility'])} | {limits.verdict(r['damping_transmissibility'], damp_lim)}"
                         f" | {r['end_stop_impacts']} | {fmt(r['end_stop_peak_force_N'])} | {fmt(r['max_travel_m'])} |")
    lines += ["", "## Plots", ""] + [f"![{p}]({p})" for p in pngs if p]
    if res.failures:
        lines += ["", "## Failed runs", ""] + [f"- {f}" for f in res.failures]
    return "\n".join(lines) + "\n"


def write_outputs(res: BenchResult, out_dir, cls: str | None) -> dict:
    """Write ``bench.csv``, ``bench.md``, ``index.html`` and the PNGs into `out_dir`; returns their paths."""
    out = Path(out_dir)
    summary = seat_summary(res.rows, res.inputs.get("seat", {}).get("label", ""))
    pngs = [_plot_curves(res, out), _plot_seat(summary, out)]
    md = _markdown(res, summary, cls, pngs)
    write_atomic(out / "bench.csv", _csv_bytes(res.rows))
    write_atomic(out / "bench.md", md.encode())
    import markdown

    body = markdown.markdown(md, extensions=["tables"])
    page = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Seat bench</title>"
            "<style>table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px}</style>"
            f"</head><body>\n{body}\n<p>{html.escape('bench.csv: one row per run')}</p></body></html>\n")
    write_atomic(out / "index.html", page.encode())
    return {"csv": out / "bench.csv", "md": out / "bench.md", "html": out / "index.html"}
