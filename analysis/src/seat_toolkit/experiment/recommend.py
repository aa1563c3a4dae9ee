"""The recommendation of ``tools/experiment``: which seat and which rule table to flash, judged by the standards.

**Envelope.** Every candidate runs on the Fig. 10 grids of the ``calibrated`` profile
(``plant_sim/config/calibrated_roller.toml``): 9 driver masses 60-100 kg at 1.67 m/s and 9 speeds 1-5 m/s at
85 kg (``--quick``: 3 + 3 points), each on the road seeds 1-3.

**Candidates.** The passive seats ``ps`` and ``ps_qzss``; each semi-active seat (``sas``, ``sas_qzss``) with
every checked-in FCL (``firmware/config/*.fcl``: the paper's Tab. 2 table, the tuned tables, the baselines
``baseline_constant.fcl`` and ``baseline_end_stop.fcl``). A rule table runs as the firmware that would be
flashed: :func:`seat_toolkit.firmware.candidate.build` makes the fixed-point build of that FCL and the run uses
its ``roller_plant --controller firmware``; its SpecHash goes into the table. Without that module the default
build's firmware runs ``seat_fuzzy.fcl`` and the other FCLs run in the plant's double-precision controller
(``--controller float --set fuzzy.*``), flagged ``float`` in the controller column and in the report.

**Per candidate.** Per seed, over the grid: the mean of a_w, VDV, crest factor and MTVV; the maximum of the
seat travel and of ISO 2631-5 D_z; the sum of the end-stop impacts; the least of the exposure hours
(2002/44/EC, :func:`seat_toolkit.analysis.exposure.exposure_hours`; the envelope's worst point limits the
day). The table gives the mean over the seeds and the seed spread (sample standard deviation, ``_sd``).

**Which metric governs (ISO 2631-1 §6.3.3).** :func:`seat_toolkit.analysis.exposure.governing` decides per run
(crest factor, MTVV/a_w and VDV/(a_w T^1/4) ratios); VDV governs a candidate when it governs any of its runs.

**The rule that picks the winner.** Eligible: every run finished, and no more end-stop impacts (mean over the
seeds of the grid sum) than the passive seat ``ps`` (end-stop impacts are a constraint, not a score). When VDV
governs any eligible candidate, all are ranked by mean VDV, otherwise by mean a_w: the lowest wins. Never
on a_w alone when VDV governs. Its reduction against ``ps`` in the ranking metric is taken per seed (same
roads); the spread of the per-seed reductions is the ±. The best fuzzy table of each semi-active seat is
compared with both baselines on the same seat in the same metric: it beats a baseline when its mean per-seed
reduction against it is positive and larger than the seed spread of those reductions (within the spread: no).
"""
from __future__ import annotations

import math
import statistics
import sys
from pathlib import Path

from seat_toolkit import fcl as fcl_lib
from seat_toolkit.experiment import paths
from seat_toolkit.experiment.spec import Spec, make_run

PROFILE = "calibrated"
SEEDS = (1, 2, 3)
PAPER_SPEED_MPS = 1.67
PAPER_MASS_KG = 85.0
PASSIVE_BASE = "ps"
SEMI_ACTIVE_SEATS = ("sas", "sas_qzss")
#: the baselines (helper tables, not fuzzy designs): FCL name -> short name
BASELINES = {"baseline_constant.fcl": "constant", "baseline_end_stop.fcl": "end-stop"}
#: the per-seed grid reductions: metric -> how the grid points are combined
GRID_MEAN = ("a_w_mps2", "vdv_mps175", "crest_factor", "mtvv_mps2")
GRID_MAX = {"max_travel_m": "defl_max_abs_m", "iso2631_5_dz_mps2": "iso2631_5_dz_mps2",
            "end_stop_peak_force_N": "end_stop_peak_force_N"}
HOURS = ("hours_to_action_a8_h", "hours_to_limit_a8_h", "hours_to_action_vdv_h", "hours_to_limit_vdv_h")
#: every per-candidate figure that is a mean over the seeds (each with its ``_sd``)
#: the daily values of the worst point for a :data:`DAY_H` day: A(8) (m/s^2) and VDV (m/s^1.75)
DAY = ("a8_day_mps2", "vdv_day_mps175")
#: ISO 2631-5 Annex C: the risk factor R of a working life (exposure.DEFAULT_CAREER) of DAY_H days at the
#: envelope's worst point (the run of the largest daily dose), by sex
RISK = ("iso2631_5_risk_R_male", "iso2631_5_risk_R_female")
MEAN_METRICS = GRID_MEAN + ("iso2631_5_dz_mps2", "end_stop_impacts", "max_travel_m") + HOURS + DAY \
    + ("end_stop_peak_force_N",) + RISK
#: the daily operating time the exposure is stated for, h (2002/44/EC A(8))
DAY_H = 8.0


def exposure_module():
    """:mod:`seat_toolkit.analysis.exposure`, or None when it is not installed (no verdict then)."""
    try:
        from seat_toolkit.analysis import exposure
    except ImportError:
        return None
    return exposure


def grid_points(quick: bool) -> list:
    """The Fig. 10 grid points ``(driver_mass_kg, speed_mps)``: the mass sweep, then the speed sweep.

    Parameters
    ----------
    quick : bool
        3 masses (60, 85, 100 kg) and 3 speeds (1, 3, 5 m/s) instead of 9 + 9.
    """
    masses = [60.0, 85.0, 100.0] if quick else [60.0 + 5.0 * k for k in range(9)]
    speeds = [1.0, 3.0, 5.0] if quick else [1.0 + 0.5 * k for k in range(9)]
    pts = [(m, PAPER_SPEED_MPS) for m in masses] + [(PAPER_MASS_KG, v) for v in speeds]
    return list(dict.fromkeys(pts))


def fcl_sets(fcl_path: Path) -> dict:
    """The plant ``--set`` keys that make ``--controller float`` run the spec of an FCL (parsed by tools/fuzzygen)."""
    spec = fcl_lib.load(Path(fcl_path))
    return {"fuzzy.rules": [int(v) for row in spec.rule for v in row],
            "fuzzy.e_centres": [float(x) for x in spec.centres["e"]],
            "fuzzy.ec_centres": [float(x) for x in spec.centres["ec"]],
            "fuzzy.out_centres": [float(x) for x in spec.centres["c_semi"]]}


def fcl_spec_hash(fcl_path: Path) -> int:
    """The SpecHash (CRC-16/CCITT-FALSE of the canonical text, tools/fuzzygen) of an FCL."""
    from seat_toolkit.fcl import fuzzygen

    return int(fuzzygen.spec_hash16(fuzzygen.load(Path(fcl_path))))


def firmware_build(fcl_path: Path, builder=None) -> dict:
    """How a rule table runs: ``{controller, plant, spec_hash, note}``.

    Parameters
    ----------
    fcl_path : Path
        The FCL.
    builder : callable, optional
        ``build(fcl_path) -> Candidate`` (``.plant``, ``.spec_hash``); default
        :func:`seat_toolkit.firmware.candidate.build` when installed.

    Returns
    -------
    dict
        ``controller`` ``firmware`` (its fixed-point build; ``plant`` None = the default build, whose firmware
        is ``seat_fuzzy.fcl``) or ``float`` (no firmware build: the plant's exact controller with the FCL's
        spec, ``note`` says why); ``spec_hash`` the 16-bit SpecHash.
    """
    fcl_path = Path(fcl_path)
    if builder is None:
        try:
            from seat_toolkit.firmware.candidate import build as builder
        except ImportError:
            builder = None
    if builder is not None:
        try:
            c = builder(fcl_path)
            return {"controller": "firmware", "plant": str(c.plant), "spec_hash": int(c.spec_hash), "note": ""}
        except Exception as e:  # noqa: BLE001 - a candidate that does not build runs flagged, the others go on
            note = f"its firmware did not build ({type(e).__name__}: {e}); ran the float controller"
            print(f"experiment: WARNING: {fcl_path.name}: {note}", file=sys.stderr)
            return {"controller": "float", "plant": None, "spec_hash": fcl_spec_hash(fcl_path), "note": note}
    if fcl_path.resolve() == paths.default_fcl().resolve():
        return {"controller": "firmware", "plant": None, "spec_hash": fcl_spec_hash(fcl_path),
                "note": "the default build's firmware"}
    return {"controller": "float", "plant": None, "spec_hash": fcl_spec_hash(fcl_path),
            "note": "no per-candidate firmware build (seat_toolkit.firmware.candidate missing): ran the float "
                    "controller"}


def candidates(config_dir: Path | None = None, builder=None) -> list:
    """The candidates ``{key, seat, controller, spec, fcl, role, spec_hash, plant, note}``: the passive seats,
    then each semi-active seat with every ``*.fcl`` in ``config_dir`` (default ``firmware/config``), sorted.

    ``role``: ``passive``, ``baseline`` (:data:`BASELINES`) or ``fuzzy``; ``controller``: ``passive``,
    ``firmware`` or ``float`` (:func:`firmware_build`, one build per FCL for both seats).

    Raises
    ------
    ValueError
        An FCL does not parse (the message: ``path:line: problem``, one line).
    """
    config_dir = Path(config_dir or paths.ROOT / "firmware" / "config")
    fcls = sorted(p for p in config_dir.glob("*.fcl") if p.is_file())
    for p in fcls:  # a checked-in FCL that does not parse: one line, before anything is built or run
        try:
            fcl_lib.load(p)
        except fcl_lib.FclError as e:
            raise ValueError(f"{p}:{e.line}: {e.message}") from None
        except (OSError, UnicodeDecodeError) as e:
            raise ValueError(f"{p}: {e}") from None
    out = [{"key": s, "seat": s, "controller": "passive", "spec": "-", "fcl": None, "role": "passive",
            "spec_hash": None, "plant": None, "note": ""} for s in ("ps", "ps_qzss")]
    builds = {p: firmware_build(p, builder) for p in fcls}
    for seat in SEMI_ACTIVE_SEATS:
        for p in fcls:
            out.append({"key": f"{seat}/{p.stem}", "seat": seat, "spec": p.name, "fcl": p,
                        "role": "baseline" if p.name in BASELINES else "fuzzy", **builds[p]})
    return out


def build_plan(cands: list, quick: bool, duration_s: float, seeds=SEEDS) -> list:
    """The runs, one group per plant binary: ``[{name, plant, spec, index}]`` (``name``: ``default`` or the
    stem of the FCL whose firmware build the plant is).

    ``plant`` None is the default ``roller_plant``; ``index[i]`` = (candidate key, (driver_mass_kg, speed_mps),
    seed) of ``spec.runs[i]``. A group is one :func:`seat_toolkit.experiment.sweep.run_sweep`.
    """
    groups: dict = {}
    for c in cands:
        sets = fcl_sets(c["fcl"]) if c["controller"] == "float" else {}
        name = "default" if c["plant"] is None else Path(c["spec"]).stem  # one build per FCL
        g = groups.setdefault(c["plant"], {"name": name,
                                           "plant": c["plant"], "runs": [], "index": []})
        for mass, speed in grid_points(quick):
            for seed in seeds:
                p = {"seat": c["seat"], "profile": PROFILE, "duration": float(duration_s), "seed": int(seed),
                     "driver_mass": mass, "speed": speed}
                if c["controller"] != "passive":
                    p["controller"] = c["controller"]
                g["runs"].append(make_run(p, sets))
                g["index"].append((c["key"], (mass, speed), int(seed)))
    return [{"name": g["name"], "plant": g["plant"], "index": g["index"],
             "spec": Spec(runs=g["runs"], source=f"recommendation ({PROFILE} profile, {g['name']} plant)")}
            for g in groups.values()]


def _mean_spread(values: list) -> tuple:
    vals = [v for v in values if v is not None and math.isfinite(v)]
    if not vals:
        return None, None
    return statistics.fmean(vals), (statistics.stdev(vals) if len(vals) > 1 else 0.0)


def _num(r: dict, key: str):
    v = r.get(key)
    return float(v) if isinstance(v, (int, float)) and math.isfinite(float(v)) else None


def _run_duration_s(r: dict) -> float | None:
    """The record length VDV was summed over: the metric ``vdv_duration_s``, else the run's duration."""
    return _num(r, "vdv_duration_s") or _num(r, "duration")


def _day_value(action: float, hours_to_action_h: float, power: float) -> float:
    """The daily value for :data:`DAY_H` h of a vibration that reaches ``action`` after ``hours_to_action_h``."""
    return 0.0 if math.isinf(hours_to_action_h) else action * (DAY_H / hours_to_action_h) ** power


def _risk(ok: list, exposure) -> dict:
    """The largest ISO 2631-5 Annex C risk factor R over the runs (each run's D_z as a :data:`DAY_H` daily dose,
    for :data:`seat_toolkit.analysis.exposure.DEFAULT_CAREER`), male and female; None without every D_z."""
    out = {}
    for key, sex in zip(RISK, ("male", "female")):
        rs = []
        for r in ok:
            dz, dur = _num(r, "iso2631_5_dz_mps2"), _run_duration_s(r)
            if dz is None or not dur:
                rs = None
                break
            sd = exposure.compressive_stress_MPa(exposure.daily_dose(dz, dur, DAY_H * 3600.0), sex)
            rs.append(exposure.risk_factor_R(sd, sex))
        out[key] = max(rs) if rs else None
    return out


def _seed_values(ok: list, exposure) -> dict:
    """One seed's grid figures (see the module docstring) and the governing metric of each run."""
    v = {m: statistics.fmean(r[m] for r in ok) if all(_num(r, m) is not None for r in ok) else None
         for m in GRID_MEAN}
    for name, col in GRID_MAX.items():
        vals = [_num(r, col) for r in ok]
        v[name] = max(vals) if all(x is not None for x in vals) else None
    v["end_stop_impacts"] = float(sum(int(r.get("end_stop_impacts", 0) or 0) for r in ok))
    v["vdv_duration_s"] = max((_run_duration_s(r) or 0.0) for r in ok)
    gov = []
    if exposure is not None:
        hours = [exposure.exposure_hours(r["a_w_mps2"], r["vdv_mps175"], _run_duration_s(r)) for r in ok]
        for h in HOURS:
            v[h] = min(float(x[h]) for x in hours)
        # the same worst point for a DAY_H day, from its hours to the action values: A(8) = A sqrt(T / T_A),
        # VDV = V (T / T_V)^(1/4) (2002/44/EC; exposure_hours inverted, no other arithmetic)
        v["a8_day_mps2"] = _day_value(exposure.EU_ACTION_A8_MPS2, v["hours_to_action_a8_h"], 0.5)
        v["vdv_day_mps175"] = _day_value(exposure.EU_ACTION_VDV_MPS175, v["hours_to_action_vdv_h"], 0.25)
        v.update(_risk(ok, exposure))
        gov = [exposure.governing(r["a_w_mps2"], r["vdv_mps175"], r["crest_factor"], r["mtvv_mps2"],
                                  _run_duration_s(r)) for r in ok]
    else:
        v.update({h: None for h in HOURS + DAY + RISK})
    return {"values": v, "governing": gov}


def aggregate(rows: list, index: list, cands: list, exposure="auto") -> list:
    """Per candidate: mean and seed spread of each of :data:`MEAN_METRICS`, and the governing metric.

    Parameters
    ----------
    rows : list of dict
        Result rows (``seat_toolkit.experiment.runner``), in the order of ``index``.
    index : list of tuple
        ``(candidate key, (driver_mass_kg, speed_mps), seed)`` of each row.
    cands : list of dict
        :func:`candidates`.
    exposure : module or None, optional
        The exposure rules (``governing``, ``exposure_hours``); default :func:`exposure_module`.

    Returns
    -------
    list of dict
        One entry per candidate: the candidate's fields (``plant`` None = the default build), each metric of :data:`MEAN_METRICS` as
        ``{"mean", "spread"}`` (m/s^2, m/s^1.75, 1, m, h, count, N), ``vdv_duration_s`` (s), ``governing``
        (``a_w`` | ``vdv`` | None without the exposure rules), ``governing_reason``, ``by_seed`` (metric ->
        seed -> value), ``runs`` and ``failed`` counts.
    """
    exposure = exposure_module() if exposure == "auto" else exposure
    by: dict = {}
    for row, (key, _pt, seed) in zip(rows, index):
        by.setdefault(key, {}).setdefault(seed, []).append(row)
    out = []
    for c in cands:
        seeds = by.get(c["key"], {})
        n = sum(len(v) for v in seeds.values())
        failed = sum(1 for v in seeds.values() for r in v if r.get("status") != "ok")
        per, gov = {}, []
        for seed, rs in sorted(seeds.items()):
            ok = [r for r in rs if r.get("status") == "ok"]
            if len(ok) == len(rs) and ok:
                sv = _seed_values(ok, exposure)
                per[seed], gov = sv["values"], gov + sv["governing"]
        entry = {k: c[k] for k in ("key", "seat", "controller", "spec", "role", "spec_hash", "note", "plant")}
        entry.update({"fcl": c["spec"] if c["fcl"] else None, "runs": n, "failed": failed,
                      "by_seed": {m: {s: v[m] for s, v in per.items()} for m in MEAN_METRICS}})
        for m in MEAN_METRICS:
            mean, spread = _mean_spread([v[m] for v in per.values()])
            entry[m] = {"mean": mean, "spread": spread}
        entry["vdv_duration_s"] = max((v["vdv_duration_s"] for v in per.values()), default=None)
        _check_spec_hash(entry, [r for v in seeds.values() for r in v if r.get("status") == "ok"])
        entry.update(_governing_of(gov, exposure))
        out.append(entry)
    return out


def _check_spec_hash(entry: dict, ok_rows: list) -> None:
    """The SpecHash the firmware runs reported (``spec_hash16`` of their meta) replaces the build's; a
    difference is stated in ``note``."""
    ran = sorted({int(r["spec_hash16"]) for r in ok_rows if isinstance(r.get("spec_hash16"), int)})
    if entry["controller"] != "firmware" or not ran or ran == [entry["spec_hash"]]:
        return
    said = "/".join(f"0x{h:04X}" for h in ran)
    was = "none" if entry["spec_hash"] is None else f"0x{entry['spec_hash']:04X}"
    entry["note"] = "; ".join(x for x in (entry["note"], f"the runs' firmware reported SpecHash {said}, not the "
                                                        f"FCL's {was}") if x)
    entry["spec_hash"] = ran[0] if len(ran) == 1 else None


def _governing_of(gov: list, exposure) -> dict:
    """A candidate's governing metric from its runs' ``(metric, reason)``: VDV if it governs any run."""
    if exposure is None:
        return {"governing": None, "governing_reason": "the ISO 2631-1 §6.3.3 rules (seat_toolkit.analysis."
                                                       "exposure) are not installed"}
    if not gov:
        return {"governing": None, "governing_reason": "no finished runs"}
    vdv = [reason for metric, reason in gov if metric == "vdv"]
    if vdv:
        return {"governing": "vdv", "governing_reason": f"VDV governs {len(vdv)} of {len(gov)} runs ({vdv[0]})"}
    return {"governing": "a_w", "governing_reason": f"a_w governs all {len(gov)} runs ({gov[0][1]})"}


METRIC_NAME = {"a_w_mps2": "a_w", "vdv_mps175": "VDV"}
METRIC_UNIT = {"a_w_mps2": "m/s²", "vdv_mps175": "m/s^1.75"}


def _reduction(base: dict, e: dict, metric: str) -> tuple:
    """Mean and spread of the per-seed reductions 100 (base - e) / base, %, over the seeds both have."""
    b, x = base["by_seed"][metric], e["by_seed"][metric]
    red = [100.0 * (b[s] - x[s]) / b[s] for s in x if s in b and b[s] and x[s] is not None]
    return _mean_spread(red)


def _signed(x: float) -> str:
    """``−12.3`` / ``+4.5`` (typographic minus), one decimal."""
    return f"−{abs(x):.1f}" if round(x, 1) < 0 else f"+{abs(x):.1f}"


def _eligible(table: list, base: dict) -> list:
    base_imp = base["end_stop_impacts"]["mean"] or 0.0
    return [e for e in table if not e["failed"] and e["runs"] and e["a_w_mps2"]["mean"] is not None
            and e["vdv_mps175"]["mean"] is not None and (e["end_stop_impacts"]["mean"] or 0.0) <= base_imp]


def baselines_verdict(table: list, metric: str) -> list:
    """Per semi-active seat: does its best fuzzy table (lowest mean ``metric``) beat both baselines? One dict per
    seat (``seat``, ``best``, ``beats_both`` True/False/None = no verdict, ``sentence``); the rule: the module
    docstring."""
    out = []
    for seat in SEMI_ACTIVE_SEATS:
        mine = [e for e in table if e["seat"] == seat and not e["failed"] and e[metric]["mean"] is not None]
        fuzzy = [e for e in mine if e["role"] == "fuzzy"]
        base = {BASELINES[e["spec"]]: e for e in mine if e["role"] == "baseline"}
        if not fuzzy:
            out.append({"seat": seat, "best": None, "beats_both": None,
                        "sentence": f"{seat}: no fuzzy table finished all its runs."})
            continue
        best = min(fuzzy, key=lambda e: e[metric]["mean"])
        missing = [f for f, n in BASELINES.items() if n not in base]
        if missing:
            out.append({"seat": seat, "best": best["key"], "beats_both": None,
                        "sentence": f"{seat}: best fuzzy table {best['spec']}; no verdict against the baselines: "
                                    f"{', '.join(missing)} not checked in or not finished."})
            continue
        parts, beats = [], True
        for name in BASELINES.values():
            b = base[name]
            r_mean, r_spread = _reduction(b, best, metric)
            within = r_mean is None or abs(r_mean) <= (r_spread or 0.0)
            beats = beats and not within and r_mean > 0
            parts.append(f"{_signed(-r_mean)} % (±{r_spread:.1f}{', within the seed spread' if within else ''}) "
                         f"against the {name} baseline")
        verdict = "beats both baselines" if beats else "does not beat both baselines"
        out.append({"seat": seat, "best": best["key"], "beats_both": beats,
                    "sentence": f"{seat}: the best fuzzy table {best['spec']} {verdict}: {METRIC_NAME[metric]} "
                                + " and ".join(parts) + "."})
    return out


def _without_impacts(ok: list, base: dict, metric: str, win: dict) -> str:
    """The clause naming the best eligible candidate without any end-stop impact ('' when there is none)."""
    clean = [e for e in ok if not (e["end_stop_impacts"]["mean"] or 0.0)]
    text = (f"; it hits its end stops ({win['end_stop_impacts']['mean']:.1f} impacts per seed over the grid, up "
            f"to {win['end_stop_peak_force_N']['mean'] or 0.0:.0f} N)")
    if not clean:
        return text + ", like every eligible candidate"
    c = min(clean, key=lambda e: e[metric]["mean"])
    c_mean, c_spread = _reduction(base, c, metric)
    what = f"flash {c['spec']} on seat {c['seat']}" if c["fcl"] else f"the passive seat {c['seat']}"
    return (text + f"; without any end-stop impact the best is: {what}: {METRIC_NAME[metric]} "
            f"{_signed(-c_mean)} % against the passive seat ps (±{c_spread:.1f})")


def recommend(table: list) -> dict:
    """The winner of :func:`aggregate`'s table by the rule of the module docstring, and the sentences.

    Returns
    -------
    dict
        ``winner`` (key), ``seat``, ``spec``, ``controller``, ``spec_hash``, ``metric`` (``a_w_mps2`` |
        ``vdv_mps175``: the ranking metric), ``governing`` (``a_w``/``vdv``/None), ``reason``, ``reason_detail``
        (the ISO 2631-1 ratios of one candidate),
        ``reduction_pct`` and ``reduction_spread_pct`` (the ranking metric against ``ps``, per seed, %),
        ``passive_wins``, ``baselines`` (:func:`baselines_verdict`), ``excluded_for_end_stops_or_failures``
        and ``sentence`` (the headline: names the governing metric).
    """
    base = next((e for e in table if e["key"] == PASSIVE_BASE), None)
    if base is None or base["failed"] or base["a_w_mps2"]["mean"] is None:
        return {"winner": None, "sentence": "No recommendation: the passive seat's runs did not all finish.",
                "baselines": []}
    ok = _eligible(table, base)
    vdv_gov = [e for e in ok if e["governing"] == "vdv"]
    known = all(e["governing"] is not None for e in ok)
    metric = "vdv_mps175" if vdv_gov else "a_w_mps2"
    if vdv_gov:
        why = (f"VDV governs (ISO 2631-1 §6.3.3) for {len(vdv_gov)} of {len(ok)} eligible candidates, so all are "
               "ranked by VDV")
        detail = f"Why VDV governs: {vdv_gov[0]['key']}: {vdv_gov[0]['governing_reason']}."
    elif known:
        why = "a_w governs (ISO 2631-1 §6.3.3) for every eligible candidate, so all are ranked by a_w"
        detail = f"Why a_w governs: {ok[0]['key']}: {ok[0]['governing_reason']}."
    else:
        why = ("a_w ranks the candidates, but which metric governs is unknown: "
               + next(e["governing_reason"] for e in ok if e["governing"] is None))
        detail = ""
    win = min(ok, key=lambda e: e[metric]["mean"])
    r_mean, r_spread = _reduction(base, win, metric)
    name, fw = METRIC_NAME[metric], win["controller"] == "float"
    if win["key"] == PASSIVE_BASE:
        what = (f"the passive seat ps wins: no seat or rule table lowers the mean {name} below ps "
                f"({win[metric]['mean']:.3f} {METRIC_UNIT[metric]}); flash nothing")
    elif win["role"] == "passive":
        what = (f"fit the passive seat {win['seat']} (no controller to flash): {name} {_signed(-r_mean)} % against "
                f"the passive seat ps (±{r_spread:.1f}); no rule table beats it")
    else:
        what = (f"flash {win['spec']} (SpecHash 0x{win['spec_hash']:04X}) on seat {win['seat']}: {name} "
                f"{_signed(-r_mean)} % against the passive seat ps (±{r_spread:.1f})"
                + (" — measured with the float controller, not its firmware" if fw else ""))
    if (win["end_stop_impacts"]["mean"] or 0.0) > 0:
        what += _without_impacts(ok, base, metric, win)
    verdicts = baselines_verdict(table, metric)
    excluded = [e["key"] for e in table if e not in ok]
    sentence = f"{why[0].upper()}{why[1:]}: {what}."
    if excluded:
        sentence += (f" Excluded (a failed run, or more end-stop impacts than ps): {', '.join(excluded)}.")
    return {"winner": win["key"], "seat": win["seat"], "spec": win["spec"], "controller": win["controller"],
            "spec_hash": win["spec_hash"], "metric": metric, "governing": "vdv" if vdv_gov else
            ("a_w" if known else None), "reason": why, "reason_detail": detail, "reduction_pct": r_mean, "reduction_spread_pct": r_spread,
            "passive_wins": win["role"] == "passive", "baselines": verdicts,
            "excluded_for_end_stops_or_failures": excluded, "sentence": sentence}
