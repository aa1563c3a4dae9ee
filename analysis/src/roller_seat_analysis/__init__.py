"""Ride-comfort analysis for the seat-suspension ECU project.

Modules
-------
iso2631
    ISO 2631-1 / ISO 8041 frequency weightings (Wk, Wd, Wf) and the metrics built on them
    (a_w, VDV, MTVV, crest factor, comfort reaction, A(8), SEAT factor).
spectral
    Welch PSD with a resolution-derived segment length, and band peaks.
logs
    Readers: the plant CSV (validated, streamed in chunks), field logs (any CSV with named columns, ASAM
    MDF4), LCM eventlogs, candump ``-L`` logs (DBC decode; the DBC and LCM types ship as package data).
summary
    Streaming one-pass summary of a log (all metrics in bounded memory).
metrics
    The one ride-metrics function of a plant run (:func:`metrics.plant_metrics`) and its schema.
constants
    Seats, the paper's reference figures (with their table/figure), the PSD band.
fcl
    The controller FCL's lexer, parser and validation (``tools/fuzzygen`` uses it).
experiment
    Sweeps on Dask, the rule optimiser, the calibration, the sensitivity study, the controller surface and
    the paper reproduction (behind ``tools/sweep``, ``tools/optimize``, ``plant_sim/calibrate``,
    ``plant_sim/run_sensitivity``, ``tools/controller_surface``, ``tools/experiment``).
sil
    The software-in-the-loop runner behind ``tools/sil`` (plant and ECU as two processes on LCM or vcan) and
    its realtime timer verdict.
report
    HTML report with embedded PNG plots.
cli
    The ``seat-analysis`` command line.
cli_parser
    The one argument parser of every command line (bad input: one line, exit 2).
"""

__version__ = "0.1.0"
