"""Experiment tooling of the seat-suspension project: sweeps on Dask, rule optimisation, the main report.

The package sits behind thin scripts (see the README); the shared options (``-o/--out``, ``--workers``,
``--scheduler``, ``--plant``, ``--no-progress``) come from :mod:`roller_seat_analysis.experiment.cli_options`:

``tools/sweep SPEC.toml -o DIR``
    :mod:`roller_seat_analysis.experiment.sweep` -- expand a TOML sweep spec (:mod:`roller_seat_analysis.experiment.spec`) into plant runs,
    execute each run as one ``dask.distributed`` task (:mod:`roller_seat_analysis.experiment.runner`), collect one results
    table with the ride-comfort metrics of the ``analysis`` package (:mod:`roller_seat_analysis.metrics`).
``tools/optimize SPEC.toml -o DIR``
    :mod:`roller_seat_analysis.experiment.optimize` -- a pymoo GA over the 25 rule consequents (optionally the inner output
    centres), objective = mean seat a_w over scenarios, constraint = suspension travel limit; writes the
    best controller as FCL (:mod:`roller_seat_analysis.experiment.fcl`) and regenerates firmware tables with ``tools/fuzzygen``.
``tools/experiment``
    :mod:`roller_seat_analysis.experiment.experiment` -- the paper reproduction: the four seats at the paper point (``sas*``
    through the SIL), the ``float`` controller, the Fig. 10 sweeps, and the report (:mod:`roller_seat_analysis.experiment.report`).
``plant_sim/calibrate``, ``plant_sim/run_sensitivity``, ``tools/controller_surface``
    :mod:`roller_seat_analysis.experiment.calibrate`, :mod:`roller_seat_analysis.experiment.sensitivity`,
    :mod:`roller_seat_analysis.experiment.controller_surface`.

Run as ``.venv/bin/python -m roller_seat_analysis.experiment {sweep,optimize,experiment,calibrate} ...``.
"""
