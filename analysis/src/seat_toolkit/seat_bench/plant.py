"""The seats × rule tables of the bench and the sweep :class:`~seat_toolkit.experiment.spec.Run` of one plant run
of one of them on a floor source (:func:`bench_run`; the bench batches them on the sweep's runner), its record
(:func:`read_record`) and one such run in this thread (:func:`run_plant`, the runner's ``execute``).

A candidate with a fuzzy table runs that table's fixed-point firmware when one is built for it: the FCL the
default build was made from (``firmware/config/seat_fuzzy.fcl``) on ``--controller firmware``, another FCL on
the plant :func:`seat_toolkit.firmware.candidate.build` makes for it where that module exists; otherwise on
``--controller float`` with the FCL's ``--set fuzzy.*`` keys, marked so in the ``controller`` column.
"""
from __future__ import annotations

import importlib.util
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from seat_toolkit.experiment import paths
from seat_toolkit.fcl import fuzzygen

__all__ = ["Candidate", "candidates", "bench_run", "read_record", "run_plant", "hash_problem", "PlantRunError",
           "FLOAT_MARK", "RECORD_COLUMNS"]

#: the controller column of a table that runs as floating point because its firmware is not built
FLOAT_MARK = "float (firmware of this FCL not built)"


class PlantRunError(RuntimeError):
    """A plant run failed (exit status and the last line of its stderr)."""


@dataclass
class Candidate:
    """One seat × rule table.

    Attributes
    ----------
    seat : str
        ``ps``, ``ps_qzss``, ``sas``, ``sas_qzss``.
    spec : str
        ``passive`` or the FCL's file name.
    controller : str
        ``passive``, ``firmware``, ``lcm``/``vcan`` (the firmware over the SIL) or :data:`FLOAT_MARK`.
    spec_hash : int or None
        FUZZY_SPEC_HASH16 of the table (None for a passive seat).
    plant : str
        The ``roller_plant`` binary.
    sets : dict
        Extra ``--set`` keys (the FCL's ``fuzzy.*`` on the float controller).
    """

    seat: str
    spec: str
    controller: str
    spec_hash: int | None
    plant: str
    sets: dict = field(default_factory=dict)

    @property
    def key(self) -> str:
        """``seat/spec``."""
        return f"{self.seat}/{self.spec}"


def _fcl_candidate(seat: str, fcl: Path, plant: str, bus: str | None) -> Candidate:
    spec_hash = fuzzygen.spec_hash16(fuzzygen.load(fcl))
    if fcl.resolve() == paths.default_fcl().resolve():
        return Candidate(seat, fcl.name, bus or "firmware", spec_hash, plant)
    if importlib.util.find_spec("seat_toolkit.firmware.candidate") is not None:
        from seat_toolkit.firmware import candidate as fw_candidate   # built per FCL by the fwbuild work

        built = fw_candidate.build(fcl, targets=("plant", "ecu") if bus else ("plant",))
        if bus and Path(built.ecu).parent != Path(built.plant).parent:
            raise RuntimeError(f"{fcl}: its seat_ecu_sil and roller_plant are not in one bin/ folder; "
                               "tools/sil needs one build tree")
        return Candidate(seat, fcl.name, bus or "firmware", int(built.spec_hash), str(built.plant))
    from seat_toolkit.experiment.recommend import fcl_sets

    return Candidate(seat, fcl.name, FLOAT_MARK, spec_hash, plant, fcl_sets(fcl))


def candidates(seats=None, specs=None, plant: str | None = None, bus: str | None = None,
               config_dir: Path | None = None) -> list:
    """The seats × rule tables: the passive seats, then each semi-active seat with each checked-in FCL.

    Parameters
    ----------
    seats : list of str, optional
        Keep only these seats (default all four).
    specs : list of path-like, optional
        The FCLs of the semi-active seats (default every ``firmware/config/*.fcl``).
    plant : str, optional
        The ``roller_plant`` (default :func:`seat_toolkit.experiment.paths.plant_path`).
    bus : {"lcm", "vcan"}, optional
        Run the firmware tables over the SIL on this bus.
    """
    plant = str(plant or paths.plant_path())
    config_dir = Path(config_dir or paths.ROOT / "firmware" / "config")
    fcls = [Path(s) for s in specs] if specs else sorted(config_dir.glob("*.fcl"))
    keep = set(seats or ("ps", "ps_qzss", "sas", "sas_qzss"))   # filtered first: no firmware built for nothing
    out = [Candidate(s, "passive", "passive", None, plant) for s in ("ps", "ps_qzss") if s in keep]
    return out + [_fcl_candidate(s, f, plant, bus) for s in ("sas", "sas_qzss") if s in keep for f in fcls]


def bench_run(c: Candidate, floor: str, mass_kg: float, seed: int, duration_s: float | None,
              profile: str = "calibrated"):
    """The sweep's :class:`~seat_toolkit.experiment.spec.Run` of one bench run: ``--floor``, ``--profile``,
    ``--driver-mass``, ``--seed``, ``--duration`` (absent: the floor file's length), ``--controller`` for the sas
    seats (``float`` with the FCL's ``--set fuzzy.*`` keys for :data:`FLOAT_MARK`), transport ``sil-lcm`` /
    ``sil-vcan`` for a table over the SIL (which needs the duration: a floor file's length)."""
    from seat_toolkit.experiment.spec import make_run

    params = {"seat": c.seat, "floor": str(floor), "profile": profile, "driver_mass": float(mass_kg),
              "seed": int(seed)}
    if c.controller in ("lcm", "vcan"):
        params["transport"] = f"sil-{c.controller}"
        if duration_s is None:
            duration_s = _file_duration_s(floor)
    if duration_s is not None:
        params["duration"] = float(duration_s)
    if c.controller != "passive":
        params["controller"] = "float" if c.controller == FLOAT_MARK else "firmware"
    return make_run(params, dict(c.sets))


def _file_duration_s(floor: str) -> float:
    """Length of a floor file on the 1 ms grid, s (tools/sil needs --duration; the plant defaults to it)."""
    with open(floor, "rb") as f:
        n = sum(1 for _ in f) - 1
    return (n - 1) / 1000.0


#: The record columns the bench reads: time (s), seat and cab-floor accelerations (m/s^2), deflection (m).
RECORD_COLUMNS = ("t_s", "seat_acc_mps2", "cab_floor_acc_mps2", "seat_defl_m")


def read_record(record) -> tuple:
    """The bench's columns of a run's record (the plant's ``.npy`` or the SIL's ``plant.csv``) and its meta JSON,
    through the toolkit's plant-record reader (:func:`seat_toolkit.logs.read_plant_csv`: every column the plant
    writes must be there, :data:`RECORD_COLUMNS` are read and validated).

    Returns
    -------
    (cols, meta) : (dict of ndarray, dict)
        :data:`RECORD_COLUMNS`: ``t_s`` (s), ``seat_acc_mps2``, ``cab_floor_acc_mps2`` (m/s^2), ``seat_defl_m``
        (m) as contiguous float64 arrays; the side file ``<record>.meta.json`` ({} without one).

    Raises
    ------
    seat_toolkit.logs.LogError
        Not a plant record (a column missing, a truncated ``.npy``, NaN, a gap): one line naming the file.
    """
    from seat_toolkit import logs

    whole = logs.read_plant_csv(record, columns=list(RECORD_COLUMNS), contiguous=True)
    return {k: np.ascontiguousarray(whole[k], dtype=np.float64) for k in RECORD_COLUMNS}, whole.meta


def _read_all(record) -> dict:
    """``analyse`` of :func:`run_plant`: the record's columns and meta, in memory (one run, no journal)."""
    cols, meta = read_record(record)
    return {"_cols": cols, "_meta": meta}


def hash_problem(c: Candidate, ran) -> str | None:
    """Why a firmware run does not count (the firmware reports another spec hash than the table's), or None."""
    if c.controller == "firmware" and ran is not None and c.spec_hash is not None and int(ran) != c.spec_hash:
        return f"{c.plant}: the firmware reports spec hash {ran}, the table {c.spec} has {c.spec_hash}"
    return None


def run_plant(c: Candidate, floor: str, mass_kg: float, seed: int, duration_s: float | None,
              profile: str = "calibrated") -> tuple:
    """One bench run in this thread, on the sweep's runner (:func:`seat_toolkit.experiment.runner.execute`), and
    its record (the bench itself batches its runs: :func:`seat_toolkit.seat_bench.bench.run_bench`).

    Returns
    -------
    (cols, meta) : (dict of ndarray, dict)
        As :func:`read_record`.

    Raises
    ------
    PlantRunError
        The plant exited non-zero or wrote no record, or the firmware ran another table.
    """
    from seat_toolkit.experiment import runner

    run = bench_run(c, floor, mass_kg, seed, duration_s, profile)
    row = runner.execute(run, run.run_id(), c.plant, analyse=_read_all)
    if row.get("status") != "ok":
        raise PlantRunError(f"{run.label()}: {row.get('error', '')}")
    why = hash_problem(c, row.get("spec_hash16"))
    if why:
        raise PlantRunError(why)
    return row["_cols"], row["_meta"]
