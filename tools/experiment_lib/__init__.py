"""Experiment tooling of the seat-suspension project: sweeps on Dask, rule optimisation, the main report.

The package sits behind three thin scripts (see the README):

``tools/sweep SPEC.toml -o DIR``
    :mod:`experiment_lib.sweep` -- expand a TOML sweep spec (:mod:`experiment_lib.spec`) into plant runs,
    execute each run as one ``dask.distributed`` task (:mod:`experiment_lib.runner`), collect one results
    table with the ride-comfort metrics of the ``analysis`` package (:mod:`experiment_lib.metrics`).
``tools/optimize SPEC.toml -o DIR``
    :mod:`experiment_lib.optimize` -- a pymoo GA over the 25 rule consequents (optionally the inner output
    centres), objective = mean seat a_w over scenarios, constraint = suspension travel limit; writes the
    best controller as FCL (:mod:`experiment_lib.fcl`) and regenerates firmware tables with ``tools/fuzzygen``.
``tools/experiment``
    :mod:`experiment_lib.experiment` -- the paper reproduction: the four seats at the paper point (``sas*``
    through the SIL), the ``float`` controller, the Fig. 10 sweeps, and the report (:mod:`experiment_lib.report`).

Run as ``PYTHONPATH=tools .venv/bin/python -m experiment_lib {sweep,optimize,experiment} ...``.
"""
