"""The optimiser spec of ``tools/optimize`` (format: :mod:`seat_toolkit.experiment.optimize`): parsing and checks.

Every bad field raises :class:`SpecError` naming ``file:line: [table] key`` and the allowed range.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

from seat_toolkit.constants import SEMI_ACTIVE
from seat_toolkit.experiment import paths
from seat_toolkit.experiment.spec import NOT_ON_FLOOR, SpecError, _check_param, _line_of, format_value

__all__ = ["SpecError", "OPT_KEYS", "OBJECTIVES", "load_opt_spec", "constraint_text", "n_constraints"]



def soil_compactor_floor() -> str:
    """The bench input a scenario names ``floor = "soil_compactor"``: the ISO 7096 class of soil compactors, as the
    seat bench's limit table declares it once (:func:`seat_toolkit.seat_bench.limits.default_class`; how sure
    that is: REFERENCE.md §9)."""
    from seat_toolkit.seat_bench import limits

    return f"iso7096:{limits.default_class()}"

#: the names a scenario's ``driver_mass`` may give instead of kg: the seat bench's test persons
TEST_PERSONS = ("light", "heavy")


def test_person_kg(name: str, where: str) -> float:
    """The mass a scenario names ``driver_mass = "light"`` or ``"heavy"``: the ISO 7096 / ISO 10326-1 test person
    as the seat bench's limit table declares it once (:func:`seat_toolkit.seat_bench.limits.mass_kg`), kg."""
    from seat_toolkit.seat_bench import limits

    if name not in TEST_PERSONS:
        raise SpecError(f"{where}: {name!r} is not a test person (allowed: a mass in kg, or one of "
                        f"{', '.join(repr(t) for t in TEST_PERSONS)})")
    return limits.mass_kg(name)


#: the objectives a spec may name: (the row field averaged over the runs, its unit, its words)
OBJECTIVES = {"a_w": ("a_w_mps2", "m/s^2", "mean seat a_w (ISO 2631-1 Wk)"),
              "vdv": ("vdv_mps175", "m/s^1.75", "mean seat VDV (ISO 2631-1 Wk)")}
OPT_KEYS = {"seed": int, "generations": int, "population": int, "seat": str, "duration": float,
            "travel_limit_m": float, "tune_out_centres": bool, "fcl": str, "seeds": list,
            "max_end_stop_impacts": int, "vdv_limit_mps175": float, "objectives": "objectives",
            "tune_input_ranges": bool, "damper_min_Nspm": float, "damper_max_Nspm": float,
            "holdout_seeds": list, "convergence_window": int, "convergence_tol_pct": float, "seed_fcls": "paths"}
DEFAULTS = {"seed": 1, "generations": 10, "population": 16, "seat": "sas_qzss", "duration": 20.0,
            "travel_limit_m": 0.05, "tune_out_centres": False, "fcl": None, "seeds": None,
            "max_end_stop_impacts": None, "vdv_limit_mps175": None, "objectives": ["a_w"],
            "tune_input_ranges": False, "damper_min_Nspm": None, "damper_max_Nspm": None,
            "holdout_seeds": None, "convergence_window": 10, "convergence_tol_pct": 0.5, "seed_fcls": []}


def _type_ok(t, v) -> bool:
    if t == "paths":
        return isinstance(v, list) and all(isinstance(x, str) for x in v)
    if t == "objectives":
        return isinstance(v, list) and bool(v) and all(isinstance(x, str) for x in v)
    if t is list:
        return isinstance(v, list) and bool(v) and all(isinstance(x, int) and not isinstance(x, bool) for x in v)
    if t is bool or isinstance(v, bool):
        return t is bool and isinstance(v, bool)
    if t is int:
        return isinstance(v, int)
    if t is float:
        return isinstance(v, (int, float))
    return isinstance(v, t)


def _type_words(t) -> str:
    return {"objectives": "a non-empty list of objective names", "paths": "a list of FCL paths", list: "a non-empty list of integer seeds"}.get(
        t, getattr(t, "__name__", str(t)))


RANGE_CHECKS = [
    ("generations", lambda v: 1 <= v <= 10000, "1..10000"), ("population", lambda v: 4 <= v <= 10000, "4..10000"),
    ("seed", lambda v: 0 <= v < 2**32, "0 <= seed < 2^32"), ("duration", lambda v: 0 < v <= 3600, "0 < s <= 3600"),
    ("travel_limit_m", lambda v: 0 < v <= 1, "0 < m <= 1"), ("seat", lambda v: v in SEMI_ACTIVE, "sas or sas_qzss"),
    ("seeds", lambda v: all(0 <= x < 2**63 for x in v) and len(set(v)) == len(v), "distinct 0 <= seed < 2^63"),
    ("holdout_seeds", lambda v: all(0 <= x < 2**63 for x in v) and len(set(v)) == len(v),
     "distinct 0 <= seed < 2^63"),
    ("max_end_stop_impacts", lambda v: 0 <= v <= 10**9, "0 <= impacts <= 1e9"),
    ("vdv_limit_mps175", lambda v: 0 < v <= 1000, "0 < m/s^1.75 <= 1000"),
    ("objectives", lambda v: set(v) <= set(OBJECTIVES) and len(set(v)) == len(v),
     "distinct names of " + ", ".join(OBJECTIVES)),
    ("damper_min_Nspm", lambda v: 0 <= v <= 4000, "0 <= N*s/m <= 4000"),
    ("damper_max_Nspm", lambda v: 0 < v <= 4000, "0 < N*s/m <= 4000"),
    ("convergence_window", lambda v: 1 <= v <= 1000, "1..1000"),
    ("convergence_tol_pct", lambda v: 0 <= v <= 100, "0 <= % <= 100")]


def _optimize_table(path: Path, text: str, doc: dict) -> dict:
    """The checked ``[optimize]`` table merged over :data:`DEFAULTS`."""
    def where(key):
        ln = _line_of(text, key)
        return f"{path}:{ln}: [optimize] {key}" if ln else f"{path}: [optimize] {key}"

    o = dict(doc.get("optimize", {}))
    for k, v in o.items():
        if k not in OPT_KEYS:
            raise SpecError(f"{where(k)}: unknown key (allowed: {', '.join(OPT_KEYS)})")
        if not _type_ok(OPT_KEYS[k], v):
            raise SpecError(f"{where(k)}: must be {_type_words(OPT_KEYS[k])}, got {v!r}")
    cfg = dict(DEFAULTS, fcl=str(paths.default_fcl()))
    cfg.update(o)
    for k, ok, allowed in RANGE_CHECKS:
        if cfg[k] is not None and not ok(cfg[k]):
            raise SpecError(f"{where(k)}: {cfg[k]!r} out of range ({allowed})")
    lo, hi = cfg["damper_min_Nspm"], cfg["damper_max_Nspm"]
    if lo is not None and hi is not None and not hi - lo >= 100:
        raise SpecError(f"{where('damper_max_Nspm')}: {hi!r} must exceed damper_min_Nspm {lo!r} by >= 100 N*s/m")
    if cfg["holdout_seeds"] and set(cfg["holdout_seeds"]) & set(cfg["seeds"] or []):
        raise SpecError(f"{where('holdout_seeds')}: must be disjoint from seeds {cfg['seeds']} (held-out seeds)")
    cfg["fcl"] = _resolve(path, cfg["fcl"])
    cfg["seed_fcls"] = [_resolve(path, f) for f in cfg["seed_fcls"]]
    for f in cfg["seed_fcls"]:
        if not Path(f).is_file():
            raise SpecError(f"{where('seed_fcls')}: {f}: not a file (FCL controllers put into generation 1)")
    try:
        cfg["spec_path"] = str(path.resolve().relative_to(paths.ROOT))
    except ValueError:
        cfg["spec_path"] = str(path)
    return cfg


def _resolve(spec: Path, f: str) -> str:
    """A spec's file path: absolute, else beside the spec if it is there, else from the repository root."""
    p = Path(f)
    if not p.is_absolute():
        p = (paths.ROOT / p) if not (spec.parent / p).exists() else (spec.parent / p)
    return str(p)


def _base_scenarios(path: Path, text: str, doc: dict, cfg: dict) -> list:
    """``[{name, params, set}]`` of the ``[[scenario]]`` tables with ``[fixed]`` applied (no seed yet)."""
    def where(key, table):
        ln = _line_of(text, key)
        return f"{path}:{ln}: [{table}] {key}" if ln else f"{path}: [{table}] {key}"

    fixed = dict(doc.get("fixed", {}))
    fixed_set = dict(fixed.pop("set", {}) or {})
    fixed_params = {}
    for k, v in fixed.items():
        kk = k.replace("-", "_")
        if kk in ("seat", "controller", "transport", "duration", "seed"):
            raise SpecError(f"{where(k, 'fixed')}: set in [optimize] (seat, duration, seeds; controller = float), "
                            f"not in [fixed]")
        fixed_params[kk] = _check_param(kk, v, where(k, "fixed"))
    scen = doc.get("scenario", [])
    if not isinstance(scen, list) or not scen:
        raise SpecError(f"{path}: need at least one [[scenario]] table")
    out = []
    for n, s in enumerate(scen, 1):
        s = dict(s)
        sets = dict(fixed_set)
        sets.update(s.pop("set", {}) or {})
        name = str(s.pop("name", "")) or None
        p = {"seat": cfg["seat"], "controller": "float", "duration": cfg["duration"], **fixed_params}
        for k, v in s.items():
            kk = k.replace("-", "_")
            v = soil_compactor_floor() if kk == "floor" and v == "soil_compactor" else v
            if kk == "driver_mass" and isinstance(v, str):
                v = test_person_kg(v, where(k, f"scenario {n}"))
            if kk in ("seat", "controller", "transport"):
                raise SpecError(f"{where(k, 'scenario')}: set in [optimize] (seat) / fixed (controller = float) "
                                f"for the optimiser, not per scenario (scenario {n})")
            p[kk] = _check_param(kk, v, where(k, f"scenario {n}"))
        if "floor" in p and set(p) & set(NOT_ON_FLOOR):
            raise SpecError(f"{path}: scenario {n}: floor (the seat bench) takes no "
                            f"{', '.join(sorted(set(p) & set(NOT_ON_FLOOR)))}")
        for k in ("fuzzy.rules", "fuzzy.out_centres", "fuzzy.e_centres", "fuzzy.ec_centres"):
            if k in sets:
                raise SpecError(f"{path}: scenario {n}: '{k}' is what the optimiser sets")
        label = name or (" ".join(f"{k}={format_value(v)}" for k, v in sorted(p.items())
                                  if k not in ("seat", "controller")) or f"scenario {n}")
        out.append({"name": label, "params": p, "set": sets})
    return out


def _with_seeds(base: list, seeds) -> list:
    """Every base scenario once per seed (``None``: the plant's own seed)."""
    out = []
    for sc in base:
        for sd in (seeds or [None]):
            q = dict(sc["params"]) if sd is None else {**sc["params"], "seed": sd}
            out.append({"name": sc["name"] if sd is None else f"{sc['name']}, seed {sd}", "params": q,
                        "set": sc["set"]})
    return out


def load_opt_spec(path) -> dict:
    """Parse and validate an optimiser spec; raises :class:`SpecError` naming file:line and field.

    Returns the ``[optimize]`` values (defaults filled in), ``scenarios`` (every scenario x tuning seed)
    and ``holdout_scenarios`` (every scenario x held-out seed; empty without ``holdout_seeds``).
    """
    path = Path(path)
    try:
        text = path.read_text()
        doc = tomllib.loads(text)
    except OSError as e:
        raise SpecError(f"{path}: cannot read ({e.strerror})") from None
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: {e}") from None
    bad = set(doc) - {"optimize", "scenario", "fixed"}
    if bad:
        raise SpecError(f"{path}: unknown table(s) {sorted(bad)} (allowed: optimize, scenario, fixed)")
    cfg = _optimize_table(path, text, doc)
    base = _base_scenarios(path, text, doc, cfg)
    cfg["scenarios"] = _with_seeds(base, cfg["seeds"])
    cfg["holdout_scenarios"] = _with_seeds(base, cfg["holdout_seeds"]) if cfg["holdout_seeds"] else []
    return cfg


def constraint_text(cfg: dict) -> str:
    """The spec's constraints in words (report and FCL note)."""
    parts = [f"max |seat deflection| <= {cfg['travel_limit_m']} m"]
    if cfg.get("max_end_stop_impacts") is not None:
        parts.append(f"end-stop impacts summed over the runs <= {cfg['max_end_stop_impacts']}")
    if cfg.get("vdv_limit_mps175") is not None:
        parts.append(f"VDV of every run <= {cfg['vdv_limit_mps175']} m/s^1.75")
    return ", ".join(parts)


def n_constraints(cfg: dict) -> int:
    """Number of inequality constraints of the spec (travel, and the optional end-stop and VDV ones)."""
    return 1 + (cfg.get("max_end_stop_impacts") is not None) + (cfg.get("vdv_limit_mps175") is not None)
