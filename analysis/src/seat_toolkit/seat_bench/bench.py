"""The seat bench: every seat × rule table on the prescribed floor, evaluated as ISO 10326-1 evaluates seats
(SEAT factor for the light and heavy test person, damping test at resonance with the inert mass, the
transmissibility curve), each plant run a ``roller_plant --floor`` process on the sweep's runner
(:func:`seat_toolkit.experiment.sweep.run_batch`: ``workers`` threads on this machine or a Dask cluster; the
figures of each record by :func:`analyse_record`, where the run ran).

:func:`run_bench` is the entry point for other tools (the experiment); it returns the ``bench.csv`` rows.
"""
from __future__ import annotations

import functools
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from seat_toolkit.analysis import summary
from seat_toolkit.analysis.summary import end_stops_of
from seat_toolkit.seat_bench import limits, signals
from seat_toolkit.seat_bench.floor_log import FLOOR_FS_HZ, BenchError, write_floor_file
from seat_toolkit.experiment import paths
from seat_toolkit.seat_bench.plant import Candidate, bench_run, hash_problem, read_record

__all__ = ["COLUMNS", "BenchConfig", "BenchResult", "run_bench", "sine_source", "analyse_record"]

#: the columns of ``bench.csv``, in order
COLUMNS = ["seat", "controller", "spec", "spec_hash", "test_mass_kg", "input", "seed", "duration_s",
           "floor_a_w_mps2", "seat_a_w_mps2", "seat_factor", "resonance_hz", "damping_transmissibility",
           "end_stop_impacts", "end_stop_peak_force_N", "max_travel_m"]
#: the per-run metrics a SEAT-input row carries beyond :data:`COLUMNS` (``row["seat_metrics"]``, not in bench.csv)
EXTRA_METRICS = ("a_w_mps2", "vdv_mps175", "crest_factor", "mtvv_mps2", "vdv_duration_s", "iso2631_5_dz_mps2")


@dataclass
class BenchConfig:
    """The bench's choices (defaults: the full bench).

    Attributes
    ----------
    duration_s : float
        Length of each SEAT run on a class input, s.
    seeds : tuple of int
        The repeats of each SEAT run (the class input's seed).
    skip_s : float
        Start-up left out of the SEAT a_w, s.
    sweep_hz : (float, float, float)
        The stepped-sine grid: first, last, step, Hz (then refined by ±step/2, ±step/4 about the peak).
    stroke_m : float
        The suspension stroke whose fraction ``pp_fraction_of_stroke`` (table) is the platform's peak-to-peak
        displacement in the damping test (default 0.080 m = twice the calibrated profile's end_stop_m).
    settle_s : float
        Transient left out of each sine step, s; then ``max(analyse_periods, analyse_s)`` are analysed.
    broadband_s : float
        Length of the broadband run for the transmissibility curve, s.
    broadband_rms_mps2 : float
        Its r.m.s., m/s^2 (flat 0.5–20 Hz).
    profile : str
        The plant profile (``calibrated``: end stops on).
    workers : int
        Plant runs at a time.
    """

    duration_s: float = 60.0
    seeds: tuple = (1, 2, 3)
    skip_s: float = 1.0
    sweep_hz: tuple = (0.5, 4.0, 0.25)
    stroke_m: float = 0.080
    settle_s: float = 8.0
    analyse_periods: int = 10
    analyse_s: float = 4.0
    broadband_s: float = 120.0
    broadband_rms_mps2: float = 1.0
    profile: str = "calibrated"
    workers: int = 2


@dataclass
class BenchResult:
    """What :func:`run_bench` measured: the rows and the curves of the report."""

    rows: list
    sweeps: dict = field(default_factory=dict)      # candidate key -> [(f_hz, T)]
    curves: dict = field(default_factory=dict)      # candidate key -> (f_hz, |H1|, coherence)
    failures: list = field(default_factory=list)    # one line per failed run
    inputs: dict = field(default_factory=dict)      # what the inputs were (for the report)


def sine_source(f_hz: float, pp_m: float) -> tuple:
    """``(source, amplitude_mps2)``: the floor ``sine:F:A`` of peak-to-peak displacement `pp_m` at `f_hz`."""
    amp = (2.0 * math.pi * f_hz) ** 2 * pp_m / 2.0
    return f"sine:{f_hz!r}:{amp!r}", amp


def _max_travel_m(cols: dict) -> float:
    """Largest |deflection − deflection at t = 0|, m (the excursion from the static position)."""
    d = cols.get("seat_defl_m")
    return float(np.max(np.abs(d - d[0]))) if d is not None and d.size else math.nan


def analyse_record(record, kind: str, skip_s: float) -> dict:
    """The bench's figures of one run's record (the runner's ``analyse``: picklable, runs where the run ran).

    Parameters
    ----------
    record : path-like
        The record (:func:`seat_toolkit.seat_bench.plant.read_record`).
    kind : {"seat", "sine:F", "broadband"}
        A SEAT run (a_w of floor and seat, SEAT factor, the seat's ISO 2631-1/-5 figures), a sine step at F Hz
        (its transmissibility by lock-in and the a_w), the broadband run (H1 and coherence, a_w, SEAT factor).
    skip_s : float
        Start-up (SEAT, broadband) or settling time (sine) left out of the figures, s.

    Returns
    -------
    dict
        ``{"bench": figures}``: ``duration_s`` (s), ``max_travel_m`` (m), ``end_stop_impacts`` (count or None),
        ``end_stop_peak_force_N`` (N or None), ``floor_a_w_mps2``, ``seat_a_w_mps2`` (m/s^2), ``seat_factor``
        and the kind's own (``seat_metrics``; ``f_hz``, ``transmissibility``; ``curve``: f in Hz, |H1|, coherence).
    """
    cols, meta = read_record(record)
    _, impacts, peak = end_stops_of(meta)
    t = cols["t_s"]
    fig = {"duration_s": float(t[-1] - t[0]) if t.size else 0.0, "max_travel_m": _max_travel_m(cols),
           "end_stop_impacts": impacts, "end_stop_peak_force_N": peak}
    seat, floor = cols["seat_acc_mps2"], cols["cab_floor_acc_mps2"]
    aw_f, aw_s, sf = signals.seat_values(seat, floor, FLOOR_FS_HZ, skip_s)
    fig.update(floor_a_w_mps2=aw_f, seat_a_w_mps2=aw_s, seat_factor=sf)
    if kind == "seat":    # beyond bench.csv's columns: the seat's ISO 2631-1 / 2631-5 figures, for the experiment
        n0 = int(round(skip_s * FLOOR_FS_HZ))
        s = summary.summarize_columns({k: cols[k][n0:] for k in ("t_s", "seat_acc_mps2", "cab_floor_acc_mps2")},
                                      FLOOR_FS_HZ, label="bench")
        fig["seat_metrics"] = {k: float(getattr(s, k)) for k in EXTRA_METRICS if k != "vdv_duration_s"}
        fig["seat_metrics"]["vdv_duration_s"] = float(s.duration_s)
    elif kind.startswith("sine:"):
        fig["f_hz"] = float(kind.split(":", 1)[1])
        fig["transmissibility"] = signals.sine_transmissibility(seat, floor, FLOOR_FS_HZ, fig["f_hz"], skip_s)
    else:
        f, h1, coh = signals.h1_estimate(floor, seat, FLOOR_FS_HZ)
        fig["curve"] = (np.asarray(f).tolist(), np.abs(h1).tolist(), np.asarray(coh).tolist())
    return {"bench": fig}


def _row(c: Candidate, mass_kg: float, label: str, seed, fig: dict) -> dict:
    """The bench.csv row of a run's figures (SEAT-related fields as the input gives them)."""
    impacts, peak = fig["end_stop_impacts"], fig["end_stop_peak_force_N"]
    return {"seat": c.seat, "controller": c.controller, "spec": c.spec,
            "spec_hash": "" if c.spec_hash is None else int(c.spec_hash), "test_mass_kg": float(mass_kg),
            "input": label, "seed": seed, "duration_s": fig["duration_s"],
            "floor_a_w_mps2": math.nan, "seat_a_w_mps2": math.nan, "seat_factor": math.nan,
            "resonance_hz": math.nan, "damping_transmissibility": math.nan,
            "end_stop_impacts": "" if impacts is None else int(impacts),
            "end_stop_peak_force_N": math.nan if peak is None else float(peak), "max_travel_m": fig["max_travel_m"]}


class _Runs:
    """The bench's plant runs on the sweep's runner (:func:`seat_toolkit.experiment.sweep.run_batch` on `client`,
    a local pool or a Dask client), one batch per plant binary (a table with its own firmware build has its own
    plant), journalled in `journal`; a failed run is reported, the others go on."""

    def __init__(self, client, journal: Path):
        self.client, self.journal = client, journal
        self.failures: list = []
        self._salt: dict = {}

    def run(self, jobs: list) -> list:
        """``jobs``: ``[(Candidate, Run, analyse kind, skip_s)]``; their figures (None: failed), in order."""
        from seat_toolkit.experiment.sweep import run_batch

        out = [None] * len(jobs)
        by_plant: dict = {}
        for k, job in enumerate(jobs):
            by_plant.setdefault(job[0].plant, []).append(k)
        for plant, ks in by_plant.items():
            salt = self._salt.setdefault(plant, paths.file_sha256(plant))
            ids = [jobs[k][1].run_id(f"{salt}|{jobs[k][2]}|{jobs[k][3]!r}") for k in ks]
            fns = {i: functools.partial(analyse_record, kind=jobs[k][2], skip_s=jobs[k][3]) for k, i in zip(ks, ids)}
            res = run_batch(self.client, [(jobs[k][1], i) for k, i in zip(ks, ids)], self.journal, plant,
                            desc="seat_bench", analyse=fns)
            for k, i in zip(ks, ids):
                out[k] = self._figures(jobs[k][0], jobs[k][1], res[i])
        return out

    def _figures(self, c: Candidate, run, row: dict):
        if row.get("status") != "ok":
            self.failures.append(f"{c.plant} {run.label()}: {row.get('error', '')}")
            return None
        why = hash_problem(c, row.get("spec_hash16"))
        if why:
            self.failures.append(why)
            return None
        return row["bench"]


def _sine_job(c: Candidate, f_hz: float, mass_kg: float, cfg: BenchConfig, pp_m: float) -> tuple:
    """The job of one stepped-sine step: settling plus ``max(analyse_periods, analyse_s)`` on the 1 ms grid."""
    source, _ = sine_source(f_hz, pp_m)
    n_s = max(cfg.analyse_periods / f_hz, cfg.analyse_s)
    duration_s = math.ceil((cfg.settle_s + n_s) * 1000.0 - 1e-6) / 1000.0    # the plant's 1 ms output grid
    return c, bench_run(c, source, mass_kg, 1, duration_s, cfg.profile), f"sine:{f_hz!r}", cfg.settle_s


def _damping_grid(cands: list, cfg: BenchConfig) -> tuple:
    """The damping test's inert mass (kg), platform peak-to-peak displacement (m), coarse grid (Hz) and its jobs."""
    mass = limits.mass_kg("inert")
    pp = limits.table()["damping"]["pp_fraction_of_stroke"] * cfg.stroke_m
    grid = signals.sweep_frequencies(*cfg.sweep_hz)
    return mass, pp, grid, [_sine_job(c, f, mass, cfg, pp) for c in cands for f in grid]


def _damping(runs: _Runs, cands: list, cfg: BenchConfig, res: BenchResult, plan: tuple, done: list) -> None:
    """The stepped-sine sweep with the inert mass (`plan`: :func:`_damping_grid`; `done`: the figures of its
    jobs), its refinement about the peak, one row per candidate."""
    mass, pp, grid, _ = plan
    lo, hi, step = cfg.sweep_hz
    per = {c.key: [r for r in done[i * len(grid):(i + 1) * len(grid)] if r is not None] for i, c in enumerate(cands)}
    fine = []
    for c in cands:
        if per[c.key]:
            f_pk, _ = signals.resonance([r["f_hz"] for r in per[c.key]], [r["transmissibility"] for r in per[c.key]])
            fine += [(c, f) for f in signals.refine_frequencies(f_pk, step, lo)]
    for r, (c, _) in zip(runs.run([_sine_job(c, f, mass, cfg, pp) for c, f in fine]), fine):
        if r is not None:
            per[c.key].append(r)
    label = f"damping: stepped sine {lo:g}-{hi:g} Hz, {pp * 1000:.3g} mm p-p"
    for c in cands:
        pts = sorted(per[c.key], key=lambda r: r["f_hz"])
        if not pts:
            continue
        res.sweeps[c.key] = [(r["f_hz"], r["transmissibility"]) for r in pts]
        f_res, t_res = signals.resonance([r["f_hz"] for r in pts], [r["transmissibility"] for r in pts])
        fig = next(r for r in pts if r["f_hz"] == f_res)
        row = _row(c, mass, label, "", fig)
        row.update(floor_a_w_mps2=fig["floor_a_w_mps2"], seat_a_w_mps2=fig["seat_a_w_mps2"], resonance_hz=f_res,
                   damping_transmissibility=t_res)
        res.rows.append(row)
    res.inputs["damping"] = {"label": label, "pp_m": pp, "mass_kg": mass, "grid_hz": grid}


def _broadband_jobs(cands: list, cfg: BenchConfig, floors_dir: Path, res: BenchResult) -> list:
    """The broadband floor (written as a floor file) and its jobs: each candidate with the inert mass."""
    path = write_floor_file(floors_dir / "broadband_0.5-20Hz.csv",
                            signals.broadband_floor(cfg.broadband_s, 1, rms_mps2=cfg.broadband_rms_mps2))
    res.inputs["broadband"] = {"label": f"random 0.5-20 Hz, {cfg.broadband_rms_mps2:g} m/s2 rms", "file": str(path)}
    mass = limits.mass_kg("inert")
    return [(c, bench_run(c, str(path), mass, 1, None, cfg.profile), "broadband", cfg.skip_s) for c in cands]


def _broadband(cands: list, res: BenchResult, done: list) -> None:
    """The H1 curve and the row of each candidate's broadband run (`done`: their figures)."""
    for c, fig in zip(cands, done):
        if fig is None:
            continue
        res.curves[c.key] = tuple(np.array(x, dtype=np.float64) for x in fig["curve"])
        row = _row(c, limits.mass_kg("inert"), res.inputs["broadband"]["label"], 1, fig)
        row.update(floor_a_w_mps2=fig["floor_a_w_mps2"], seat_a_w_mps2=fig["seat_a_w_mps2"],
                   seat_factor=fig["seat_factor"])
        res.rows.append(row)


def _seat_jobs(cands: list, src: str, seeds, dur, cfg: BenchConfig) -> list:
    """The SEAT runs: every candidate × light and heavy test person × seed; ``[(key, job)]``."""
    masses = [limits.mass_kg("light"), limits.mass_kg("heavy")]
    return [((c, m, s), (c, bench_run(c, src, m, s, dur, cfg.profile), "seat", cfg.skip_s))
            for c in cands for m in masses for s in seeds]


def _seat(keys: list, label: str, done: list) -> list:
    """The bench.csv rows of the SEAT runs `keys` (``(candidate, mass, seed)``) from their figures `done`."""
    rows = []
    for (c, m, s), fig in zip(keys, done):
        if fig is not None:
            row = _row(c, m, label, s, fig)
            row.update(floor_a_w_mps2=fig["floor_a_w_mps2"], seat_a_w_mps2=fig["seat_a_w_mps2"],
                       seat_factor=fig["seat_factor"], seat_metrics=fig["seat_metrics"])
            rows.append(row)
    return rows


def run_bench(cands: list, out_dir, cls: str | None = None, floor_file: str | None = None,
              floor_label: str | None = None, cfg: BenchConfig | None = None, client=None,
              scheduler: str | None = None) -> BenchResult:
    """Run the bench: every run on the sweep's runner (:func:`seat_toolkit.experiment.sweep.run_batch`), one batch
    per plant binary for the SEAT runs, the stepped-sine sweep and the broadband run, then one per plant for the
    sweep's refinement about each resonance.

    Parameters
    ----------
    cands : list of Candidate
        The seats × tables (:func:`seat_toolkit.seat_bench.plant.candidates`).
    out_dir : path-like
        The output folder (its ``floors/`` gets the floor files).
    cls : str, optional
        The input spectral class ``EM1`` … ``EM9`` of the SEAT runs (default the table's default class).
    floor_file : str, optional
        Instead of a class: a floor file on the 1 ms grid (:func:`seat_toolkit.seat_bench.floor_log.prepare_floor_log`),
        run once per mass (a deterministic input: repeats would be identical).
    floor_label : str, optional
        The ``input`` column of the floor file's rows.
    cfg : BenchConfig, optional
    client : LocalPool or distributed.Client, optional
        Where the runs go; default a local pool of ``cfg.workers`` threads (one with a SIL table: one SIL run at a
        time, each pins its plant and ECU to one CPU), or the Dask scheduler ``scheduler`` (its workers must see
        the plants and the floor files at the same paths).

    Returns
    -------
    BenchResult
        ``rows`` (dicts with :data:`COLUMNS`), the sweeps and H1 curves, the failed runs.

    A stop signal (:class:`seat_toolkit.experiment.sweep.Interrupted`, with the handlers of
    :func:`seat_toolkit.experiment.sweep.run_stoppable`) kills the running plants and goes on as the exception.
    """
    from seat_toolkit.experiment.optimize import client_or_local

    cfg = cfg or BenchConfig()
    if floor_file is None:
        cls = cls or limits.default_class()
        if cls not in limits.classes():
            raise BenchError(f"--class {cls}: unknown; allowed {', '.join(limits.classes())}")
    floors_dir = Path(out_dir) / "floors"
    floors_dir.mkdir(parents=True, exist_ok=True)
    res = BenchResult(rows=[])
    workers = 1 if any(c.controller in ("lcm", "vcan") for c in cands) else cfg.workers
    if floor_file is None:
        src, label, seeds, dur = f"iso7096:{cls}", f"iso7096:{cls}", cfg.seeds, cfg.duration_s
    else:
        src, label, seeds, dur = str(floor_file), floor_label or f"log:{Path(floor_file).name}", (1,), None
    seat = _seat_jobs(cands, src, seeds, dur, cfg)
    plan = _damping_grid(cands, cfg)
    sines = plan[3]
    broad = _broadband_jobs(cands, cfg, floors_dir, res)
    with tempfile.TemporaryDirectory(prefix="seat_bench_journal.") as tmp, \
            client_or_local(client, scheduler, workers) as cl:
        runs = _Runs(cl, Path(tmp) / "runs.jsonl")
        # one batch per plant for the SEAT runs, the coarse sweep and the broadband run; then the refinement
        done = runs.run([job for _, job in seat] + sines + broad)
        res.rows += _seat([k for k, _ in seat], label, done[:len(seat)])
        res.inputs["seat"] = {"label": label, "class": cls, "masses_kg": [limits.mass_kg("light"),
                                                                           limits.mass_kg("heavy")],
                              "seeds": list(seeds)}
        _damping(runs, cands, cfg, res, plan, done[len(seat):len(seat) + len(sines)])
        _broadband(cands, res, done[len(seat) + len(sines):])
    res.failures = runs.failures
    return res
