"""The shared options of the toolkit's command lines: one spelling, one help text, one check.

``tools/sweep``, ``tools/optimize``, ``plant_sim/calibrate``, ``tools/experiment`` and ``plant_sim/run_sensitivity``
take ``-o/--out``, ``--workers``, ``--scheduler``, ``--plant`` and ``--no-progress`` where they apply;
:func:`add_shared` adds them, :func:`shared_problem` checks them, and :func:`parse_checked` parses a spec tool's
command line (spec, output folder, shared options) with one line and exit status 2 for the first bad input.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.cli_parser import Parser  # noqa: F401  (the spec tools' parser: cli_options.Parser)
from seat_toolkit.experiment import paths


def add_shared(ap: argparse.ArgumentParser, *, out_help: str = "output folder", out_default: str | None = None,
               out_aliases: tuple = (), workers: bool = True, workers_aliases: tuple = (), workers_default: int | None = None,
               scheduler: bool = True, plant: bool = True, progress: bool = True) -> None:
    """Add the shared options to ``ap``.

    Parameters
    ----------
    ap : argparse.ArgumentParser
    out_help : str
        Help text of ``-o/--out`` (what the folder receives).
    out_default : str, optional
        Default folder; without one ``-o`` is required.
    out_aliases : tuple of str
        Other spellings of ``-o/--out`` the tool keeps (e.g. ``--out-dir``).
    workers, scheduler, plant, progress : bool
        Whether the tool has ``--workers N``, ``--scheduler tcp://HOST:PORT``, ``--plant PATH``, ``--no-progress``.
    workers_aliases : tuple of str
        Other spellings of ``--workers`` the tool keeps (e.g. ``--jobs``).
    workers_default : int, optional
        Default number of parallel runs (None: the CPU count).
    """
    ap.add_argument("-o", "--out", *out_aliases, dest="out", required=out_default is None, default=out_default,
                    metavar="DIR",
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


#: the longest name of one path component (bytes; Linux NAME_MAX) and of a whole path (PATH_MAX - 1)
NAME_MAX_BYTES = 255
PATH_MAX_BYTES = 4095


def out_problem(out: str) -> str | None:
    """Why ``-o`` cannot be the output folder (exists as a non-folder, a file on its path, empty, a name
    component over :data:`NAME_MAX_BYTES` or a path over :data:`PATH_MAX_BYTES`), or None."""
    if not out:
        return "-o '': not a folder name"
    raw = os.fsencode(out)
    if b"\0" in raw:
        return "-o: a NUL byte in the folder name"
    if len(raw) > PATH_MAX_BYTES:
        return f"-o: the path has {len(raw)} bytes (allowed <= {PATH_MAX_BYTES})"
    for part in raw.split(b"/"):
        if len(part) > NAME_MAX_BYTES:
            return (f"-o {os.fsdecode(part[:24])}...: a name component of {len(part)} bytes "
                    f"(allowed <= {NAME_MAX_BYTES})")
    p = Path(out)
    for q in [p, *p.parents]:
        if q.exists() or q.is_symlink():
            if not q.is_dir():
                return f"-o {out}: {'is' if q == p else f'{q} is'} not a folder"
            return None
    return None


def files_problem(names):
    """An ``out_check`` for :func:`parse_checked`: the first output file of ``names`` (in the folder) that is a
    link, folder, FIFO or device, which the tool would not replace (:func:`seat_toolkit.files.refusal`), as one
    line ``-o DIR: NAME is ...``, or None; checked before any run. A name that cannot be examined (no search
    permission on the folder) is one line too, ``-o DIR: NAME: REASON``."""
    def check(out) -> str | None:
        for name in names:
            try:
                why = files.refusal(Path(out) / name)
            except OSError as e:
                return f"-o {out}: {name}: {e.strerror or e}"
            if why:
                return f"-o {out}: {name} {why}"
        return None
    return check


def parse_checked(ap: Parser, argv, load, out_check=None):
    """Parse ``argv`` of a spec tool and check its input in the order a user fixes it.

    ``--workers`` first, then the spec (``load(path)``; its ``SpecError`` is the one-line message), then the
    output folder (:func:`out_problem`, then ``out_check(folder)``, the tool's own: one line or None) and the
    plant (:func:`shared_problem`).

    Returns
    -------
    tuple
        ``(args, spec, None)``, or ``(args, None, 2)`` after printing the problem (exit status of bad input).
    """
    from seat_toolkit.experiment.spec import SpecError

    a = ap.parse_args(argv)
    if a.workers is not None and a.workers < 1:
        return a, None, ap.fail(shared_problem(a, need_plant=False))
    try:
        spec = load(a.spec)
    except SpecError as e:
        return a, None, ap.fail(e)
    problem = out_problem(a.out) or (out_check and out_check(a.out)) or shared_problem(a)
    if problem:
        return a, None, ap.fail(problem)
    return a, spec, None
