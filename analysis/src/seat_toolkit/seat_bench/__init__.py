"""The seat bench (``tools/seat_bench``): the seat alone on a prescribed floor (an ISO 7096 input spectral class,
a sine, a measured log), evaluated as seats are certified (ISO 10326-1: SEAT factor for the light and heavy test
person, damping test at resonance with the inert mass, transmissibility curve), for every seat × rule table.

For other tools::

    from seat_toolkit.seat_bench import BenchConfig, candidates, run_bench
    res = run_bench(candidates(), "out/bench", cls="EM6", cfg=BenchConfig(duration_s=20, seeds=(1,)))
    res.rows        # the bench.csv rows (dicts with COLUMNS)

Modules: :mod:`.floor_log` (a log as the plant's floor file, resampled to 1 kHz), :mod:`.signals` (SEAT, sine
transmissibility, H1 and coherence), :mod:`.limits` (the acceptance-limit table), :mod:`.plant` (the seats ×
tables, one plant run as a sweep Run), :mod:`.bench` (:func:`run_bench`: the runs on the sweep's runner,
``seat_toolkit.experiment.sweep.run_batch``), :mod:`.report` (bench.csv/md, index.html), :mod:`.cli` (``tools/seat_bench``;
its output folder changed only by a complete bench: :class:`seat_toolkit.files.StagedFolder`).
"""
from seat_toolkit.seat_bench.bench import COLUMNS, BenchConfig, BenchResult, run_bench
from seat_toolkit.seat_bench.floor_log import BenchError, prepare_floor_log
from seat_toolkit.seat_bench.plant import Candidate, candidates

__all__ = ["COLUMNS", "BenchConfig", "BenchResult", "run_bench", "BenchError", "prepare_floor_log", "Candidate",
           "candidates"]
