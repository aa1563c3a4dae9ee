"""The seat bench in the main job: every candidate on the seat alone, on the soil-compactor class's input or on
the user's measured floor, ranked by the same rule as the calibrated roller, and where the two disagree.

``tools/experiment`` runs :func:`run` beside the calibrated-roller recommendation (:mod:`.recommend`) and writes
the bench's own outputs (``bench.csv``, ``bench.md``, ``index.html``, :mod:`seat_toolkit.seat_bench.report`) into
``DIR/bench/``. With ``--floor LOG`` the bench runs on that log instead of the class input and its ranking is
the recommendation: its first sentence names the log, its duration and its floor a_w.

**The rule** (the one :mod:`.recommend` applies on the roller): per candidate (seat × rule table) the SEAT-input
runs (the light and heavy test person, the seeds) give the mean seat a_w and VDV and the sum of the end-stop
impacts; ISO 2631-1 §6.3.3 (:func:`seat_toolkit.analysis.exposure.governing`) decides per run which governs,
VDV governing a candidate when it governs any of its runs. Eligible: every run finished and no more end-stop
impacts than the passive seat ``ps``. When VDV governs any eligible candidate all are ranked by mean VDV,
otherwise by mean a_w: the lowest wins.
"""
from __future__ import annotations

import math
import statistics
from pathlib import Path

__all__ = ["bench_config", "candidate_key", "rank", "run", "sentence", "disagreement", "RANKING_HEADER",
           "ranking_rows", "markdown", "summary", "attach"]

PASSIVE_BASE = "ps"
#: the columns of the bench's ranking table (``recommendation.md`` and ``index.html``: :func:`ranking_rows`)
RANKING_HEADER = ["rank", "candidate", "controller", "SpecHash", "a_w m/s²", "VDV m/s^1.75", "SEAT", "governs",
                  "end-stop impacts", "max travel mm", "eligible"]


def bench_config(quick: bool, workers: int | None = None):
    """The bench's :class:`~seat_toolkit.seat_bench.BenchConfig` in the experiment: the full bench (60 s SEAT runs,
    seeds 1-3), or with ``quick`` 10 s runs on seed 1 and a 30 s broadband run."""
    from seat_toolkit.seat_bench import BenchConfig

    cfg = BenchConfig(duration_s=10.0, seeds=(1,), broadband_s=30.0) if quick else BenchConfig()
    if workers:
        cfg.workers = int(workers)
    return cfg


def candidate_key(row: dict) -> str:
    """The recommendation's key of a bench row: ``ps``, ``ps_qzss`` or ``<seat>/<FCL stem>``."""
    return row["seat"] if row["controller"] == "passive" else f"{row['seat']}/{Path(row['spec']).stem}"


def rank(rows: list, label: str) -> list:
    """The candidates of the bench's SEAT-input rows (``input == label``), best first, by the module's rule.

    Returns
    -------
    list of dict
        ``key``, ``seat``, ``spec``, ``controller``, ``spec_hash``, ``a_w_mps2``, ``vdv_mps175``,
        ``seat_factor`` (from the a_w averaged over the runs, ISO 10326-1), ``end_stop_impacts`` (sum),
        ``max_travel_m``, ``governing_metric``, ``eligible`` (bool), ``metric`` (the ranking metric's key).
    """
    from seat_toolkit.analysis import exposure

    groups: dict = {}
    for r in rows:
        if r.get("input") == label and "seat_metrics" in r:
            groups.setdefault(candidate_key(r), []).append(r)
    table = []
    for key, rs in groups.items():
        ms = [r["seat_metrics"] for r in rs]
        gov = ["vdv" if exposure.governing(m["a_w_mps2"], m["vdv_mps175"], m["crest_factor"], m["mtvv_mps2"],
                                           m["vdv_duration_s"])[0] == "vdv" else "a_w" for m in ms]
        aw_floor = statistics.fmean(r["floor_a_w_mps2"] for r in rs)
        table.append({"key": key, "seat": rs[0]["seat"], "spec": rs[0]["spec"], "controller": rs[0]["controller"],
                      "spec_hash": rs[0]["spec_hash"],
                      "a_w_mps2": statistics.fmean(m["a_w_mps2"] for m in ms),
                      "vdv_mps175": statistics.fmean(m["vdv_mps175"] for m in ms),
                      "seat_factor": statistics.fmean(r["seat_a_w_mps2"] for r in rs) / aw_floor,
                      "end_stop_impacts": sum(int(r["end_stop_impacts"] or 0) for r in rs),
                      "max_travel_m": max(r["max_travel_m"] for r in rs),
                      "governing_metric": "vdv" if "vdv" in gov else "a_w"})
    base = next((e for e in table if e["key"] == PASSIVE_BASE), None)
    limit = base["end_stop_impacts"] if base else math.inf
    runs = max((len(rs) for rs in groups.values()), default=0)   # a candidate with fewer runs had one fail
    for e in table:
        e["eligible"] = len(groups[e["key"]]) == runs and e["end_stop_impacts"] <= limit
    metric = "vdv_mps175" if any(e["eligible"] and e["governing_metric"] == "vdv" for e in table) else "a_w_mps2"
    for e in table:
        e["metric"] = metric
    return sorted(table, key=lambda e: (not e["eligible"], e[metric]))


def run(out_dir, quick: bool, plant=None, floor_log=None, time_col=None, floor_col=None, workers=None) -> dict:
    """Run the bench into ``out_dir`` (``bench.csv``, ``bench.md``, ``index.html``, ``floors/``).

    Parameters
    ----------
    out_dir : path-like
        The bench's folder (created).
    quick : bool
        The short bench (:func:`bench_config`).
    plant : path-like, optional
        The ``roller_plant`` of the passive seats and of the default rule table.
    floor_log, time_col, floor_col : optional
        A measured floor (any log ``seat-analysis`` reads) and its column names, instead of the class input.
    workers : int, optional
        Plant runs at a time.

    Returns
    -------
    dict
        ``input`` (the SEAT input's label), ``class`` (or None), ``log`` (``source``, ``duration_s``,
        ``floor_a_w_mps2``, ``mean_removed_mps2``; None without a log), ``ranking`` (:func:`rank`), ``rows``, ``failures``.
    """
    from seat_toolkit import seat_bench
    from seat_toolkit.seat_bench import limits, report

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = bench_config(quick, workers)
    cands = seat_bench.candidates(plant=str(plant) if plant else None)
    log = None
    if floor_log is not None:
        floor_file = out / "floors" / "field_floor.csv"
        floor_file.parent.mkdir(parents=True, exist_ok=True)
        info = seat_bench.prepare_floor_log(floor_log, floor_file, time_col, floor_col)
        label, cls = f"log:{Path(floor_log).name}", None
        res = seat_bench.run_bench(cands, out, floor_file=str(floor_file), floor_label=label, cfg=cfg)
        log = {"source": str(floor_log), "duration_s": float(info["duration_s"]),
               "mean_removed_mps2": float(info["mean_removed_mps2"])}
    else:
        cls = limits.default_class()
        label = f"iso7096:{cls}"
        res = seat_bench.run_bench(cands, out, cls=cls, cfg=cfg)
    report.write_outputs(res, out, cls)
    ranking = rank(res.rows, label)
    if log is not None:
        floors = [r["floor_a_w_mps2"] for r in res.rows if r.get("input") == label]
        log["floor_a_w_mps2"] = statistics.fmean(floors) if floors else math.nan
    return {"input": label, "class": cls, "log": log, "ranking": ranking, "rows": res.rows,
            "failures": list(res.failures)}


def _name(e: dict) -> str:
    return e["key"] if e["controller"] == "passive" else f"{e['seat']} with {e['spec']}"


def sentence(bench: dict) -> str:
    """The bench's headline: its winner, by which metric, on which input (a log: its name, duration, floor a_w)."""
    ok = [e for e in bench["ranking"] if e["eligible"]]
    if bench["log"]:
        lg = bench["log"]
        where = (f"On the measured floor {Path(lg['source']).name} ({lg['duration_s']:.1f} s, floor a_w "
                 f"{lg['floor_a_w_mps2']:.3f} m/s², its mean {lg.get('mean_removed_mps2', 0.0):.3g} m/s² removed, "
                 "the seat alone)")
    else:
        where = f"On the seat bench (ISO 7096 class {bench['class']}, the seat alone)"
    if not ok:
        return where + ": no candidate finished all its runs within the passive seat's end-stop impacts."
    w = ok[0]
    m = "VDV" if w["metric"] == "vdv_mps175" else "a_w"
    val = w[w["metric"]]
    return (f"{where}, {m} governs (ISO 2631-1 §6.3.3): fit {_name(w)} ({m} {val:.3g}, SEAT {w['seat_factor']:.3f}, "
            f"{w['end_stop_impacts']} end-stop impacts).")


def disagreement(rec: dict | None, bench: dict) -> str:
    """Where the calibrated roller's recommendation and the bench's ranking disagree, in one paragraph."""
    ok = [e for e in bench["ranking"] if e["eligible"]]
    if not rec or not rec.get("winner") or not ok:
        return "The roller and the bench cannot be compared: one of them has no winner."
    b = ok[0]["key"]
    order = [e["key"] for e in ok]
    if rec["winner"] == b:
        return f"The calibrated roller and the seat bench agree: both pick {rec['winner']}."
    pos = order.index(rec["winner"]) + 1 if rec["winner"] in order else None
    where = (f"the bench ranks it {pos} of {len(order)}" if pos else
             "on the bench it is not eligible (end-stop impacts above the passive seat's, or a failed run)")
    return (f"They disagree: the calibrated roller picks {rec['winner']}, the seat bench {b}; {where}. "
            "The roller's cab floor is one machine's response on one soil; the bench input is the class's "
            "spectrum: check the tuning on a measured floor (`tools/experiment --floor LOG`).")


def ranking_rows(ranking: list) -> list:
    """The rows (strings, :data:`RANKING_HEADER`) of the bench's ranking table, best first: the one formatter of
    both its Markdown and its HTML table."""
    rows = []
    for i, e in enumerate(ranking, 1):
        sh = f"0x{int(e['spec_hash']):04X}" if e["spec_hash"] not in ("", None) else "-"
        rows.append([str(i), _name(e), e["controller"], sh, f"{e['a_w_mps2']:.3f}", f"{e['vdv_mps175']:.3f}",
                     f"{e['seat_factor']:.3f}", e["governing_metric"], str(e["end_stop_impacts"]),
                     f"{e['max_travel_m'] * 1e3:.1f}", "yes" if e["eligible"] else "no"])
    return rows


def markdown(bench: dict, rec: dict | None) -> str:
    """The bench section of ``recommendation.md``: the headline, the agreement, the ranking table."""
    from seat_toolkit.experiment.recommend_report import md_table   # that module imports this one

    lines = [f"## The seat bench ({bench['input']})", "", sentence(bench), "", disagreement(rec, bench), ""]
    lines += md_table(RANKING_HEADER, ranking_rows(bench["ranking"]))
    lines += ["", "Means over the light and heavy test person and the seeds; SEAT from the mean a_w (ISO 10326-1). "
              "The damping test, the transmissibility curves and the acceptance limits (none public: no verdict) "
              "are in `bench/bench.md` and `bench/index.html`.", ""]
    return "\n".join(lines)


def summary(bench: dict) -> dict:
    """The bench's part of ``summary.json``: the input, the log, the headline and the ranking (no raw rows)."""
    return {"input": bench["input"], "class": bench["class"], "log": bench["log"], "sentence": sentence(bench),
            "ranking": bench["ranking"], "failures": bench["failures"]}


def attach(rec: dict | None, bench: dict | None) -> dict | None:
    """The recommendation (:func:`seat_toolkit.experiment.recommend_report.summarise`) with the bench beside it:
    ``rec["bench"]`` (headline, agreement, ranking), its section appended to ``rec["markdown"]``. With a measured
    floor (``--floor``) the bench's ranking is the recommendation: its sentence (the log's name, duration and
    floor a_w) leads, the roller's follows."""
    if rec is None or bench is None:
        return rec
    r = rec.get("recommendation") or {}
    agree = disagreement(r, bench)
    rec["bench"] = {"sentence": sentence(bench), "disagreement": agree, "ranking": bench["ranking"],
                    "input": bench["input"], "log": bench["log"]}
    rec["markdown"] = rec["markdown"].rstrip("\n") + "\n\n" + markdown(bench, r)
    if bench["log"]:
        rec["roller_sentence"] = rec["sentence"]
        rec["sentence"] = f"{sentence(bench)} On the calibrated roller: {rec['roller_sentence']}"
        rec["markdown"] = f"**{rec['sentence']}**\n\n" + rec["markdown"]
    return rec
