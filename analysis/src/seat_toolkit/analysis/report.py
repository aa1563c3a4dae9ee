"""HTML report: time series, PSD overlay (paper Fig. 9 style), a_w bars (Fig. 8b) and the summary table.

:func:`write_report` renders everything in memory first and then replaces ``DIR/index.html`` atomically
(:func:`seat_toolkit.files.write_atomic`, a link followed on purpose): a failure leaves an existing report untouched.  The PNGs are embedded
as data URIs, so ``index.html`` is the whole report.  No timestamps: same logs → same bytes.
"""
from __future__ import annotations

import base64
import html
import io
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from seat_toolkit import files, logs  # noqa: E402
from seat_toolkit.analysis import iso2631  # noqa: E402
from seat_toolkit.analysis.summary import PSD_BAND_HZ, REDUCTION_CONVENTION, Summary, reduction_pct  # noqa: E402

__all__ = ["write_report", "render_html", "figure_time_series", "figure_psd", "figure_aw_bars"]

_COLORS = ["#1f4e9c", "#d1495b", "#2a9d4b", "#e09f1f", "#7b4fa8", "#3a9fbf", "#8c564b", "#555555"]


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _envelope(t: np.ndarray, y: np.ndarray, max_points: int = 40000):
    """Min/max envelope for plotting long records without losing the peaks."""
    if t.size <= max_points:
        return t, y
    b = int(math.ceil(t.size / (max_points // 2)))
    n = (t.size // b) * b
    tb = t[:n].reshape(-1, b)[:, 0]
    yb = y[:n].reshape(-1, b)
    return np.repeat(tb, 2), np.column_stack([yb.min(axis=1), yb.max(axis=1)]).ravel()


def figure_time_series(ss: list[Summary], zoom_s: float = 2.0):
    """Seat acceleration vs time, one row per log: the whole record (min/max envelope) and a `zoom_s` detail
    from the middle of the record; shared axes so the logs compare at a glance."""
    fig, axes = plt.subplots(len(ss), 2, figsize=(11, 1.7 + 1.5 * len(ss)), sharey=True, squeeze=False,
                             gridspec_kw={"width_ratios": [3, 1]})
    t_mid = min(0.5 * (s.t_s[0] + s.t_s[-1]) for s in ss)
    z0, z1 = t_mid - zoom_s / 2, t_mid + zoom_s / 2
    for i, s in enumerate(ss):
        c = _COLORS[i % len(_COLORS)]
        ax, axz = axes[i]
        t, y = _envelope(s.t_s, s.seat_acc_mps2)
        ax.plot(t, y, lw=0.5, color=c)
        ax.axvspan(z0, z1, color="k", alpha=0.08, lw=0)
        ax.set_ylabel("m/s²")
        ax.text(0.005, 0.95, f"{s.label}: a_w = {s.a_w_mps2:.3f} m/s², RMS = {s.rms_mps2:.3f} m/s², "
                             f"peak |a_w(t)| = {s.crest_factor * s.a_w_mps2:.2f} m/s²",
                transform=ax.transAxes, va="top", fontsize=8.5, bbox=dict(facecolor="white", alpha=0.8, lw=0))
        m = (s.t_s >= z0) & (s.t_s <= z1)
        axz.plot(s.t_s[m], s.seat_acc_mps2[m], lw=0.7, color=c)
        axz.set_xlim(z0, z1)
        for a in (ax, axz):
            a.grid(alpha=0.3)
        if i < len(ss) - 1:
            ax.tick_params(labelbottom=False)
            axz.tick_params(labelbottom=False)
    t_lo = min(s.t_s[0] for s in ss)
    t_hi = max(s.t_s[-1] for s in ss)
    for ax in axes[:, 0]:
        ax.set_xlim(t_lo, t_hi)
    axes[-1, 0].set_xlabel("time t (s)")
    axes[-1, 1].set_xlabel(f"time t (s), {zoom_s:g} s detail (shaded)")
    fig.suptitle("Driver seat vertical acceleration (unweighted)", fontsize=11)
    fig.tight_layout()
    return fig


def figure_psd(ss: list[Summary]):
    """PSD overlay on log axes, the 0.5–4 Hz band shaded and each band peak marked (paper Fig. 9)."""
    fig, ax = plt.subplots(figsize=(10, 5.2))
    ax.axvspan(*PSD_BAND_HZ, color="#f2c94c", alpha=0.25, lw=0,
               label=f"{PSD_BAND_HZ[0]:g}–{PSD_BAND_HZ[1]:g} Hz band")
    fmax = 1.0
    for i, s in enumerate(ss):
        c = _COLORS[i % len(_COLORS)]
        f, p = s.psd_f_hz[1:], s.psd_pxx[1:]
        ax.loglog(f, p, lw=1.0, color=c, label=f"{s.label}: max {s.psd_peak_m2ps3:.3g} at {s.psd_peak_hz:.2f} Hz")
        ax.plot([s.psd_peak_hz], [s.psd_peak_m2ps3], "o", ms=5, color=c, mec="k", mew=0.5)
        fmax = max(fmax, f[-1])
    ax.set_xlim(max(0.1, ss[0].psd_resolution_hz), min(fmax, 100.0))
    lo = min(np.percentile(s.psd_pxx[1:], 1) for s in ss)
    hi = max(s.psd_pxx[1:].max() for s in ss)
    if lo > 0 and hi > 0:
        ax.set_ylim(max(lo, hi * 1e-9), hi * 3)
    ax.set_xlabel("frequency f (Hz)")
    ax.set_ylabel("PSD of seat acceleration  ((m/s²)²/Hz = m²·s⁻³)")
    ax.set_title(f"Seat acceleration PSD (Welch, Hann, resolution {ss[0].psd_resolution_hz:g} Hz)", fontsize=11)
    ax.grid(which="both", alpha=0.3)
    ax.legend(fontsize=8.5, loc="lower left")
    fig.tight_layout()
    return fig


def figure_aw_bars(ss: list[Summary], base: Summary):
    """Bars of a_w (weighted) and the unweighted RMS per log, reductions vs the baseline (paper Fig. 8b)."""
    fig, ax = plt.subplots(figsize=(max(6.5, 1.6 * len(ss) + 2), 4.6))
    x = np.arange(len(ss))
    wdt = 0.38
    aw = [s.a_w_mps2 for s in ss]
    rm = [s.rms_mps2 for s in ss]
    b1 = ax.bar(x - wdt / 2, aw, wdt, color="#1f4e9c", label=f"a_w ({ss[0].weighting}-weighted, ISO 2631-1)")
    b2 = ax.bar(x + wdt / 2, rm, wdt, color="#9db4d9", label="RMS unweighted (paper Eq. 17 as printed)")
    for bars, vals, key in ((b1, aw, "a_w_mps2"), (b2, rm, "rms_mps2")):
        for bar, v, s in zip(bars, vals, ss):
            red = reduction_pct(v, getattr(base, key))
            txt = f"{v:.3f}" if s is base else f"{v:.3f}\n(red. {red:+.1f} %)"
            ax.annotate(txt, (bar.get_x() + bar.get_width() / 2, v), xytext=(0, 2), textcoords="offset points",
                        ha="center", va="bottom", fontsize=8)
    ax.axhline(iso2631.EU_ACTION_VALUE_MPS2, color="#e09f1f", ls="--", lw=1,
               label=f"EU action value A(8) = {iso2631.EU_ACTION_VALUE_MPS2} m/s² (8 h)")
    ax.set_xticks(x, [s.label for s in ss])
    ax.set_ylabel("m/s²")
    ax.set_ylim(0, max(max(aw), max(rm), iso2631.EU_ACTION_VALUE_MPS2) * 1.3)
    ax.set_title(f"Seat acceleration RMS; reduction in % vs {base.label}", fontsize=11)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


def _table(ss: list[Summary], base: Summary) -> str:
    def red(s, key):
        r = reduction_pct(getattr(s, key), getattr(base, key))
        return "" if s is base or not math.isfinite(r) else f" <small>(red. {r:+.1f} %)</small>"

    cols = [("log", None), (f"a_w ({ss[0].weighting}) m/s²", "a_w_mps2"), ("RMS unweighted m/s²", "rms_mps2"),
            ("VDV m/s<sup>1.75</sup>", "vdv_mps175"), ("MTVV m/s²", "mtvv_mps2"), ("crest factor", "crest_factor"),
            (f"PSD peak {PSD_BAND_HZ[0]:g}–{PSD_BAND_HZ[1]:g} Hz (m/s²)²/Hz", "psd_peak_m2ps3"),
            ("at Hz", "psd_peak_hz"), ("comfort (ISO 2631-1 Annex C)", "comfort"),
            ("A(8) m/s² (EU 2002/44/EC)", "a8_mps2"), ("SEAT factor", "seat_factor"),
            ("duration s", "duration_s")]
    out = ["<table><tr>" + "".join(f"<th>{c}</th>" for c, _ in cols) + "</tr>"]
    for s in ss:
        cells = []
        for _, key in cols:
            if key is None:
                cells.append(f"<td><b>{html.escape(s.label)}</b><br><small>{html.escape(s.path)}</small></td>")
                continue
            v = getattr(s, key)
            if isinstance(v, str):
                cells.append(f"<td>{html.escape(v)}</td>")
            elif key == "a8_mps2":
                cells.append(f"<td>{v:.3f}<br><small>{html.escape(s.a8_status)}</small></td>")
            elif key in ("psd_peak_hz", "duration_s"):
                cells.append(f"<td>{v:.3f}</td>" if key == "psd_peak_hz" else f"<td>{v:.1f}</td>")
            else:
                r = red(s, key) if key in ("a_w_mps2", "rms_mps2", "vdv_mps175", "mtvv_mps2", "psd_peak_m2ps3") else ""
                cells.append(f"<td>{v:.4g}{r}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def render_html(ss: list[Summary], baseline: Summary | None = None, title: str = "Seat ride comfort") -> str:
    """The whole report as one HTML string (PNG plots embedded)."""
    base = baseline or ss[0]
    imgs = [("Seat acceleration PSD", _png(figure_psd(ss))),
            ("Weighted and unweighted RMS", _png(figure_aw_bars(ss, base))),
            ("Time series", _png(figure_time_series(ss)))]
    notes = "".join(f"<li><b>{html.escape(s.label)}</b>: {html.escape(n)}</li>" for s in ss for n in s.notes)
    css = ("body{font-family:sans-serif;max-width:1150px;margin:1em auto;color:#222}"
           "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #bbb;padding:3px 6px;"
           "text-align:right}th{background:#eef}td:first-child{text-align:left}img{max-width:100%}")
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title><style>{css}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f"<p>In parentheses (red.): reduction vs <b>{html.escape(base.label)}</b>; "
        f"{html.escape(REDUCTION_CONVENTION)}. Weighting {ss[0].weighting} "
        "(ISO 2631-1 / ISO 8041, causal digital filter); the unweighted RMS is the paper's Eq. (17) as printed. "
        f"PSD: Welch, Hann window, 50 % overlap, resolution {ss[0].psd_resolution_hz:g} Hz, one-sided, "
        "(m/s²)²/Hz. VDV: 4th-power dose; MTVV: max 1 s running RMS; crest factor on the weighted signal; "
        f"A(8) for {ss[0].exposure_hours:g} h of this vibration per day, EU action 0.5 / limit 1.15 m/s².</p>",
        "<h2>Summary</h2>", _table(ss, base),
        f"<ul>{notes}</ul>" if notes else "",
    ]
    for h, b64 in imgs:
        parts.append(f"<h2>{html.escape(h)}</h2><img alt='{html.escape(h)}' src='data:image/png;base64,{b64}'>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def report_target(out_dir) -> Path:
    """The file ``out_dir/index.html`` is written to: itself, or the regular file it links to (a dangling link:
    the file it names).

    Raises
    ------
    seat_toolkit.logs.LogError
        If `out_dir` exists and is not a directory, or ``index.html`` is (or links to) a folder, FIFO, device
        or socket: those are never replaced.
    """
    d = Path(out_dir)
    if d.exists() and not d.is_dir():
        raise logs.LogError(d, "output exists and is not a directory")
    index = d / "index.html"
    why = files.refusal(index, follow_link=True)
    if why:
        raise logs.LogError(index, why)
    return files.write_target(index, follow_link=True)


def write_report(ss: list[Summary], out_dir, baseline: Summary | None = None,
                 title: str = "Seat ride comfort") -> Path:
    """Render and write ``out_dir/index.html`` atomically (a temp file beside the target, renamed onto it;
    a link is followed to its regular file, which is replaced, and stays a link); returns its path.

    Raises
    ------
    seat_toolkit.logs.LogError
        If `out_dir` exists and is not a directory, or ``index.html`` is not (a link to) a regular file.
    seat_toolkit.logs.WriteError
        If the folder cannot be created or the file written (nothing is left behind: no temp file, no folder
        this call created).
    """
    d = Path(out_dir)
    report_target(d)
    text = render_html(ss, baseline, title)          # everything that can fail happens before touching DIR
    try:
        files.write_atomic(d / "index.html", text, follow_link=True, make_dirs=True)
    except OSError as e:
        raise logs.WriteError(d, f"cannot write the report: {e.strerror or e}") from None
    return d / "index.html"
