"""The shared options of the toolkit's command lines: one spelling, one help text, one check.

``tools/sweep``, ``tools/optimize``, ``plant_sim/calibrate``, ``tools/experiment`` and ``plant_sim/run_sensitivity``
take ``-o/--out``, ``--workers``, ``--scheduler``, ``--plant`` and ``--no-progress`` where they apply;
:func:`add_shared` adds them, :func:`shared_problem` checks them.
"""
from __future__ import annotations

import argparse
import os
import sys

from roller_seat_analysis.experiment import paths


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error ``PROG: error: MESSAGE (see PROG --help)`` and exit status 2."""

    def error(self, message):  # noqa: D102
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(2)

    def fail(self, problem) -> int:
        """Print ``PROG: PROBLEM`` (one line) on stderr; returns the exit status 2 of bad input."""
        sys.stderr.write(f"{self.prog}: {problem}\n")
        return 2


def add_shared(ap: argparse.ArgumentParser, *, out_help: str = "output folder", out_default: str | None = None,
               workers: bool = True, workers_aliases: tuple = (), workers_default: int | None = None,
               scheduler: bool = True, plant: bool = True, progress: bool = True) -> None:
    """Add the shared options to ``ap``.

    Parameters
    ----------
    ap : argparse.ArgumentParser
    out_help : str
        Help text of ``-o/--out`` (what the folder receives).
    out_default : str, optional
        Default folder; without one ``-o`` is required.
    workers, scheduler, plant, progress : bool
        Whether the tool has ``--workers N``, ``--scheduler tcp://HOST:PORT``, ``--plant PATH``, ``--no-progress``.
    workers_aliases : tuple of str
        Other spellings of ``--workers`` the tool keeps (e.g. ``--jobs``).
    workers_default : int, optional
        Default number of parallel runs (None: the CPU count).
    """
    ap.add_argument("-o", "--out", required=out_default is None, default=out_default, metavar="DIR",
                    help=out_help + ("" if out_default is None else f" (default {out_default})"))
    if scheduler:
        ap.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="address of an existing Dask scheduler (default: the runs on this machine, --workers threads)")
    if workers:
        ap.add_argument("--workers", *workers_aliases, dest="workers", type=int, default=workers_default,
                        metavar="N", help="parallel runs on this machine: threads, each running one plant (default: "
                                          + ("the CPU count" if workers_default is None else str(workers_default))
                                          + ")")
    if plant:
        ap.add_argument("--plant", metavar="PATH",
                        help="roller_plant binary (default: $SEAT_PLANT, else $SEAT_BUILD_DIR/bin/roller_plant, "
                             "else build/release/bin/roller_plant)")
    if progress:
        ap.add_argument("--no-progress", action="store_true", help="no progress bar")


def plant_of(args) -> str:
    """The plant binary the arguments select: ``--plant`` or :func:`paths.plant_path`."""
    return str(getattr(args, "plant", None) or paths.plant_path())


def shared_problem(args, need_plant: bool = True) -> str | None:
    """One line naming the first bad shared option, or None.

    ``--workers`` must be >= 1; the plant (:func:`plant_of`) must be an executable file unless the runs go to
    a ``--scheduler`` (whose workers have their own checkout) or ``need_plant`` is False.
    """
    w = getattr(args, "workers", None)
    if w is not None and w < 1:
        return "--workers must be >= 1"
    if need_plant and not getattr(args, "scheduler", None):
        plant = plant_of(args)
        if not (os.path.isfile(plant) and os.access(plant, os.X_OK)):
            return (f"plant binary {plant} not found or not executable (build it: cmake --build --preset release "
                    f"--target roller_plant, or pass --plant PATH)")
    return None
