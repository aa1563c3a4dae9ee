"""``seat-analysis`` — the command line over :mod:`seat_toolkit.analysis.summary` and :mod:`seat_toolkit.analysis.report`.

Exit codes: 0 ok, 1 ``check`` limit exceeded or an output not written (stdout, the report), 2 bad input (one
line on stderr, no traceback), 130/143/129 interrupted by SIGINT/SIGTERM/SIGHUP (one line, no partial report).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import threading

from seat_toolkit import __version__
from seat_toolkit.cli_parser import Parser
from seat_toolkit.constants import PSD_BAND_HZ

# The log readers and the metrics (numpy, scipy, pyarrow, matplotlib) load inside the commands: `--help`,
# `--version` and argument errors import none of them (tests/analysis/test_cli_imports.py checks it).
WEIGHTING_NAMES = ("Wd", "Wf", "Wk")        # = sorted(seat_toolkit.analysis.iso2631.WEIGHTINGS), checked by a test
EU_ACTION_VALUE_MPS2, EU_LIMIT_VALUE_MPS2 = 0.5, 1.15   # = seat_toolkit.analysis.iso2631's, checked by a test

PROG = "seat-analysis"


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (v > 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return v


def _hours(text: str) -> float:
    v = _positive(text)
    if v > 24:
        raise argparse.ArgumentTypeError(f"{text!r} must be in (0, 24] h")
    return v


def _career(text: str) -> tuple:
    """``AGE:YEARS:DAYS`` as three numbers (their ranges: seat_toolkit.analysis.exposure.Career, checked by the
    command so that an argument error loads no numpy)."""
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        return tuple(float(x) for x in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not START_AGE:YEARS:DAYS_PER_YEAR (e.g. 20:40:240)") from None


def _column(text: str) -> str:
    if not text.strip() or text != text.strip() or any(ch in text for ch in "\0\n\r"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a column/channel name (non-empty, no surrounding "
                                         f"blanks or line breaks)")
    return text


def _out_dir(text: str) -> str:
    if not text:
        raise argparse.ArgumentTypeError("'' is not a folder name")
    return text


def _common(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("field logs (any CSV with a header row; ASAM MDF4 .mf4)")
    g.add_argument("--time-col", type=_column, metavar="NAME",
                   help="CSV column with the time in s (uniform sampling, >= 160 Hz; below 1 kHz the record is "
                        "resampled to >= 1 kHz before weighting); not used for MDF (time = the channel's master)")
    g.add_argument("--acc-col", type=_column, metavar="NAME",
                   help="CSV column or MDF channel with the seat vertical acceleration in m/s^2 "
                        "(MDF default: seat_acc_mps2)")
    g.add_argument("--floor-col", type=_column, metavar="NAME",
                   help="optional CSV column or MDF channel with the cab-floor (seat base) vertical acceleration "
                        "in m/s^2, for the SEAT factor (MDF default: cab_floor_acc_mps2 if present)")
    p.add_argument("--weighting", choices=WEIGHTING_NAMES, default="Wk",
                   help="frequency weighting of the seat acceleration (default Wk, vertical)")
    p.add_argument("--resolution", type=_positive, default=0.1, metavar="HZ",
                   help="PSD frequency resolution in Hz (default 0.1; the record must be >= 1/HZ s)")
    p.add_argument("--hours", type=_hours, default=8.0, metavar="H",
                   help="daily exposure duration for A(8) and the ISO 2631-5 daily dose (default 8 h)")
    p.add_argument("--career", type=_career, default=(20.0, 40.0, 240.0), metavar="AGE:YEARS:DAYS",
                   help="the working life ISO 2631-5 Annex C's risk factor R is stated for: start age 15-65 "
                        "years, 1-50 years of exposure, 1-366 days a year, last year begun before age 80 "
                        "(default 20:40:240)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (subcommands summary, compare, check, report)."""
    ap = Parser(prog=PROG, description="ISO 2631-1 ride-comfort metrics, PSD and reports from plant/SIL logs "
                                       "(plant CSV; LCM eventlog with the plant state) and field logs (any CSV "
                                       "with named columns, ASAM MDF4). Every output names the columns or "
                                       "channel used.",
                epilog="exit codes: 0 ok, 1 a `check` limit exceeded or an output not written (stdout, the "
                       "report), 2 bad input or usage (one line on stderr naming the file, line or option), "
                       "130/143/129 interrupted by SIGINT/SIGTERM/SIGHUP (one line; no partial report left)",
                formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=Parser)

    p = sub.add_parser("summary", help="a table of metrics per log")
    p.add_argument("logs", nargs="+", metavar="LOG")
    p.add_argument("--json", action="store_true", help="machine-readable JSON on stdout")
    _common(p)

    p = sub.add_parser("compare", help="percentage reductions vs a baseline log (like the paper)")
    p.add_argument("logs", nargs="+", metavar="LOG")
    p.add_argument("--baseline", required=True, metavar="LOG")
    p.add_argument("--json", action="store_true")
    _common(p)

    p = sub.add_parser("check", help="exit 1 with a one-line reason when a limit is exceeded (CI gates)")
    p.add_argument("log", metavar="LOG")
    p.add_argument("--max-aw", type=_positive, required=True, metavar="X", help="limit on a_w in m/s^2")
    p.add_argument("--max-psd-peak", type=_positive, metavar="Y",
                   help=f"limit on the {PSD_BAND_HZ[0]}-{PSD_BAND_HZ[1]} Hz PSD peak in (m/s^2)^2/Hz")
    _common(p)

    p = sub.add_parser("report", help="DIR/index.html with embedded plots and the summary table")
    p.add_argument("logs", nargs="+", metavar="LOG")
    p.add_argument("-o", "--out", required=True, metavar="DIR", type=_out_dir,
                   help="output folder (created; DIR/index.html is replaced atomically; if it is a symlink, the "
                        "regular file it links to is replaced and the link kept; a folder, FIFO or device "
                        "there is refused)")
    p.add_argument("--baseline", metavar="LOG", help="log for the reductions (default: the first LOG)")
    p.add_argument("--title", default="Seat ride comfort")
    _common(p)
    return ap


def _emit(text: str) -> None:
    """Print `text` on stdout and flush it: a failed write (disk full, e.g. ``> /dev/full``) is a
    :class:`seat_toolkit.logs.WriteError` naming stdout (exit 1); a closed pipe stays a BrokenPipeError."""
    from seat_toolkit import logs

    try:
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as e:
        raise logs.WriteError("stdout", f"cannot write the output: {e.strerror or e}") from None


def _summaries(paths, args, **kw) -> list:
    """Each log opened once by the reader (:func:`seat_toolkit.logs.open_log`) and summarised from what it
    returned (:func:`seat_toolkit.analysis.summary.summarize_log`)."""
    from seat_toolkit import logs
    from seat_toolkit.analysis.exposure import Career
    from seat_toolkit.analysis.summary import summarize_log

    age, years, days = args.career
    try:
        career = Career(age, int(years) if years == int(years) else years, days)
    except ValueError as e:
        raise logs.LogError("--career", str(e)) from None
    out = []
    for p in paths:
        log = logs.open_log(p, logs.SUMMARY_COLUMNS, time_col=args.time_col, acc_col=args.acc_col,
                            floor_col=args.floor_col)
        out.append(summarize_log(log, weighting=args.weighting, resolution_hz=args.resolution, hours=args.hours,
                                 career=career, **kw))
    return out


def _fmt(x: float, nd: int = 4) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{nd}g}"


def _pct(x: float) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.1f}"


def _pct_p(p) -> str:
    return "n/a" if p is None or not math.isfinite(p) else f"{100 * p:.1f} %"


def _end_stops(s) -> str:
    if getattr(s, "end_stop_impacts", None) is None:
        return "n/a (no plant meta data)"
    if s.end_stops_enabled is False:
        return "none fitted (0)"
    return f"{s.end_stop_impacts} (peak force {_fmt(s.end_stop_peak_force_N)} N)"


def format_summary(s) -> str:
    """Human-readable table of one summary."""
    rows = [
        (f"a_w ({s.weighting}, ISO 2631-1)", f"{_fmt(s.a_w_mps2)} m/s^2"),
        ("RMS unweighted (paper Eq. 17)", f"{_fmt(s.rms_mps2)} m/s^2"),
        ("VDV", f"{_fmt(s.vdv_mps175)} m/s^1.75"),
        ("MTVV (1 s running RMS)", f"{_fmt(s.mtvv_mps2)} m/s^2"),
        ("end-stop impacts", _end_stops(s)),
        ("crest factor", _fmt(s.crest_factor, 3)),
        (f"PSD peak {PSD_BAND_HZ[0]:g}-{PSD_BAND_HZ[1]:g} Hz",
         f"{_fmt(s.psd_peak_m2ps3)} (m/s^2)^2/Hz at {_fmt(s.psd_peak_hz)} Hz (resolution {s.psd_resolution_hz:g} Hz)"),
        ("comfort (ISO 2631-1 Annex C)", s.comfort),
        (f"A(8) for {s.exposure_hours:g} h/day, EU 2002/44/EC",
         f"{_fmt(s.a8_mps2)} m/s^2: {s.a8_status} (action {EU_ACTION_VALUE_MPS2}, "
         f"limit {EU_LIMIT_VALUE_MPS2})"),
        ("SEAT factor (ISO 10326-1)", f"{_fmt(s.seat_factor, 3)} (floor a_w {_fmt(s.floor_a_w_mps2)} m/s^2)"),
        ("governing (ISO 2631-1 6.3.3)", f"{s.governing_metric}: {s.governing_reason}"),
        ("D_z (ISO 2631-5:2018)", f"{_fmt(s.iso2631_5_dz_mps2)} m/s^2 over {s.duration_s:.1f} s; D_zd "
         f"{_fmt(s.iso2631_5_dzd_mps2)} m/s^2 for {s.exposure_hours:g} h/day, S_d (male) "
         f"{_fmt(s.iso2631_5_sd_male_MPa)} MPa"),
        ("risk factor R (ISO 2631-5 Annex C)", f"male {_fmt(s.iso2631_5_risk_R_male, 3)} (P {_pct_p(s.iso2631_5_injury_p_male)}), "
         f"female {_fmt(s.iso2631_5_risk_R_female, 3)} (P {_pct_p(s.iso2631_5_injury_p_female)}), "
         f"{s.iso2631_5_career or 'n/a'}; no limit (R 0.72/1.42/2.17 male, 0.52/0.87/1.20 female at "
         f"P 10/50/90 %)"),
        ("hours/day to EU 2002/44/EC", f"A(8) action {_fmt(s.hours_to_action_a8_h)} h, limit "
         f"{_fmt(s.hours_to_limit_a8_h)} h; VDV action {_fmt(s.hours_to_action_vdv_h)} h, limit "
         f"{_fmt(s.hours_to_limit_vdv_h)} h (n/a: never)"),
    ]
    w = max(len(k) for k, _ in rows)
    head = f"== {s.label}  ({s.path}: {s.duration_s:.1f} s at {s.fs_hz:g} Hz, {s.n_samples} samples)"
    lines = [head, f"  {'source':<{w}}  {s.source}"] + [f"  {k:<{w}}  {v}" for k, v in rows] + \
        [f"  note: {n}" for n in s.notes]
    return "\n".join(lines)


def reduction_pct(value: float, base: float) -> float:
    """Percentage reduction of `value` relative to `base` (:func:`seat_toolkit.analysis.summary.reduction_pct`)."""
    from seat_toolkit.analysis.summary import reduction_pct as red

    return red(value, base)


_COMPARED = [("a_w_mps2", "a_w"), ("rms_mps2", "RMS"), ("vdv_mps175", "VDV"), ("mtvv_mps2", "MTVV"),
             ("psd_peak_m2ps3", "PSD peak")]


def compare_rows(summaries: list, base) -> list[dict]:
    """Per log: each metric and its reduction in % vs `base`."""
    out = []
    for s in summaries:
        row = {"label": s.label, "path": s.path}
        for key, _ in _COMPARED:
            row[key] = getattr(s, key)
            row[key + "_reduction_pct"] = reduction_pct(getattr(s, key), getattr(base, key))
        row["psd_peak_hz"] = s.psd_peak_hz
        out.append(row)
    return out


def _cmd_summary(args) -> int:
    ss = _summaries(args.logs, args)
    if args.json:
        _emit(json.dumps([s.to_dict() for s in ss], indent=2, allow_nan=False))
    else:
        _emit("\n\n".join(format_summary(s) for s in ss))
    return 0


def _cmd_compare(args) -> int:
    paths = [args.baseline] + [p for p in args.logs if p != args.baseline]
    ss = _summaries(paths, args)
    rows = compare_rows(ss, ss[0])
    if args.json:
        clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
                 for r in rows]
        _emit(json.dumps({"baseline": ss[0].to_dict(), "rows": clean}, indent=2, allow_nan=False))
        return 0
    lw = max(len(r["label"]) for r in rows)
    from seat_toolkit.analysis.summary import REDUCTION_CONVENTION

    hdr = f"{'log':<{lw}}" + "".join(f"  {name:>10} {'red.%':>7}" for _, name in _COMPARED) + "  f_peak Hz"
    lines = [f"baseline: {ss[0].label} ({ss[0].path}); units m/s^2, VDV m/s^1.75, PSD (m/s^2)^2/Hz; "
             f"{REDUCTION_CONVENTION}", hdr]
    for r in rows:
        lines.append(f"{r['label']:<{lw}}" + "".join(
            f"  {_fmt(r[k]):>10} {_pct(r[k + '_reduction_pct']):>7}" for k, _ in _COMPARED)
            + f"  {_fmt(r['psd_peak_hz']):>9}")
    _emit("\n".join(lines))
    return 0


def _cmd_check(args) -> int:
    from seat_toolkit import logs

    s = _summaries([args.log], args)[0]
    if s.a_w_mps2 > args.max_aw:
        _emit(f"FAIL {args.log}: a_w {s.a_w_mps2:.4g} m/s^2 > max {args.max_aw:g} m/s^2")
        return 1
    if args.max_psd_peak is not None and not math.isfinite(s.psd_peak_m2ps3):
        raise logs.LogError(args.log, f"record too short for a {args.resolution:g} Hz PSD "
                                      f"(needs >= {1 / args.resolution:g} s); cannot check --max-psd-peak")
    if args.max_psd_peak is not None and s.psd_peak_m2ps3 > args.max_psd_peak:
        _emit(f"FAIL {args.log}: PSD peak {s.psd_peak_m2ps3:.4g} (m/s^2)^2/Hz at {s.psd_peak_hz:.3f} Hz "
              f"> max {args.max_psd_peak:g}")
        return 1
    extra = (f", PSD peak {s.psd_peak_m2ps3:.4g} <= {args.max_psd_peak:g} (m/s^2)^2/Hz"
             if args.max_psd_peak is not None else "")
    _emit(f"OK {args.log}: a_w {s.a_w_mps2:.4g} <= {args.max_aw:g} m/s^2{extra}")
    return 0


def _cmd_report(args) -> int:
    from seat_toolkit import logs
    from seat_toolkit.analysis import report

    report.report_target(args.out)                   # a bad -o fails before the logs are read
    paths = list(dict.fromkeys(args.logs))
    base_path = args.baseline or paths[0]
    if base_path not in paths:
        paths.insert(0, base_path)
    ss = _summaries(paths, args, keep_psd=True, keep_series=True)
    for s in ss:
        if s.psd_pxx is None:
            raise logs.LogError(s.path, f"record too short for a {args.resolution:g} Hz PSD "
                                        f"(needs >= {1 / args.resolution:g} s); use a coarser --resolution")
    base = ss[paths.index(base_path)]
    out = report.write_report(ss, args.out, baseline=base, title=args.title)
    _emit(f"wrote {out}")
    return 0


_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class _Signalled(BaseException):
    """SIGINT, SIGTERM or SIGHUP arrived (``signum``): unwinds the command, so temp files are removed."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _raise_signalled(signum, _frame):
    for s in _SIGNALS:                   # a second Ctrl-C while unwinding: no second exception, one line
        signal.signal(s, signal.SIG_IGN)
    raise _Signalled(signum)


def main(argv=None) -> int:
    """Entry point of ``seat-analysis`` / ``python -m seat_toolkit``; returns the exit code."""
    args = build_parser().parse_args(argv)
    from seat_toolkit import logs

    cmd = {"summary": _cmd_summary, "compare": _cmd_compare, "check": _cmd_check, "report": _cmd_report}
    in_main = threading.current_thread() is threading.main_thread()     # signal.signal works only there
    old = {s: signal.signal(s, _raise_signalled) for s in _SIGNALS} if in_main else {}
    try:
        return cmd[args.cmd](args)
    except (KeyboardInterrupt, _Signalled) as e:
        signum = getattr(e, "signum", signal.SIGINT)
        sys.stderr.write(f"{PROG}: interrupted by {signal.Signals(signum).name}; nothing written\n")
        old = {s: signal.SIG_IGN for s in old}  # stopping: a repeated signal must not kill the exit (128 + N)
        return 128 + signum
    except logs.WriteError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return 1
    except logs.LogError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return 2
    except BrokenPipeError:                      # e.g. `seat-analysis summary ... | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as e:
        sys.stderr.write(f"{PROG}: error: {e.filename or ''}: {e.strerror or e}\n")
        return 2
    finally:
        for s, h in old.items():
            signal.signal(s, h)


if __name__ == "__main__":
    sys.exit(main())
