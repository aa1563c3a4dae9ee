"""Sweep specifications: a TOML file naming plant parameters and their values or ranges.

Format (all tables optional except that something must be given)::

    [fixed]                    # one value per parameter, applied to every run
    duration = 60              # s
    seed = 1
    controller = "firmware"    # float | firmware   (only passed for the semi-active seats sas, sas_qzss)
    transport = "plant"        # plant (in-process) | sil-lcm | sil-vcan (tools/sil: seat, duration, seed, profile,
                               # floor, driver_mass, controller = "firmware" and set keys only)
    profile = "calibrated"     # paper (default) | calibrated: roller_plant --profile
    [fixed.set]                # any plant `--set key=value`
    "actuator.tau_s" = 0.0

    [vary]                     # swept parameters: a list, or a range table
    seat = ["ps", "sas", "ps_qzss", "sas_qzss"]
    driver_mass = { start = 60, stop = 100, step = 5 }     # inclusive of stop
    [vary.set]
    "soil.k_ps" = { start = 1e8, stop = 3e8, num = 3 }      # linspace

    [options]
    mode = "grid"              # grid (cartesian product, default) | zip (lists of equal length, paired)
    keep_csv = false           # keep every run's plant CSV under DIR/runs/<id>/  (remote workers: DIR on a shared disk)
    skip_s = 0.0               # transient discarded before the metrics, s

Parameters (TOML key -> plant CLI): seat -> --seat, controller -> --controller, duration -> --duration,
seed -> --seed, speed -> --speed, driver_mass -> --driver-mass, road -> --road, drum_freq -> --drum-freq,
config -> --config, profile -> --profile (paper | calibrated), floor -> --floor (the seat bench: ``iso7096:EM1``
.. ``iso7096:EM9``, ``sine:F_HZ:AMP_MPS2`` or a CSV/.npy floor file; not with speed, road, drum_freq); ``set`` tables -> ``--set key=value`` (lists are joined with commas, e.g. fuzzy.rules).
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import os
import stat
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from seat_toolkit.constants import SEATS, SEMI_ACTIVE
from seat_toolkit.experiment.paths import ROOT

#: the plant's parameter table (one ``X(section, key, member, kind, type, default, min, max, unit, doc)`` row
#: per key): the ranges a spec's seed and ``set`` values are checked against, so that a sweep fails here,
#: not in every run
PLANT_TABLE = ROOT / "plant_sim" / "src" / "params.h"
#: the plant's largest ``sim.seed`` (its table's), used when :data:`PLANT_TABLE` is not reachable
SEED_MAX = 9.0e15
_ROW = re.compile(r"X\(\s*(\w+),\s*(\w+),\s*\w+,\s*(NUM|INT|BOOL|CHOICE),\s*[\w:<>]+,\s*[^,]+,"
                  r"\s*([-+.\deE]+),\s*([-+.\deE]+),")


def read_plant_table(path: Path) -> dict:
    """``{"section.key": (kind, min, max)}`` of the plant's parameter table in the header at `path`.

    Raises
    ------
    OSError, UnicodeDecodeError
        The header cannot be read.
    """
    text = path.read_text(encoding="utf-8")
    return {f"{m[1]}.{m[2]}": (m[3], float(m[4]), float(m[5])) for m in _ROW.finditer(text)}


@lru_cache(maxsize=1)
def plant_table() -> dict:
    """The plant's table (:func:`read_plant_table` of :data:`PLANT_TABLE`); empty when not reachable."""
    try:
        return read_plant_table(PLANT_TABLE)
    except (OSError, UnicodeDecodeError):
        return {}


def seed_max() -> float:
    """The largest seed the plant takes: its table's ``sim.seed`` maximum, else :data:`SEED_MAX`."""
    row = plant_table().get("sim.seed")
    return row[2] if row else SEED_MAX


def _regular_or_missing(v: str) -> bool:
    """A ``config`` path: a regular file (or a link to one), or absent (then every run reports it)."""
    try:
        return stat.S_ISREG(os.stat(v).st_mode)
    except FileNotFoundError:
        return True
    except OSError:
        return False

CONTROLLERS = ("float", "firmware")
TRANSPORTS = ("plant", "sil-lcm", "sil-vcan")
ROADS = tuple("ABCDEFGH") + ("paper",)
PROFILES = ("paper", "calibrated")  # roller_plant --profile (plant_sim/MODEL.md section K)
#: the ISO 7096 input spectral classes of roller_plant --floor iso7096:CLASS (plant_sim/src/iso7096.cpp)
FLOOR_CLASSES = tuple(f"EM{i}" for i in range(1, 10))
#: the run keys that make no sense on the seat bench (roller_plant refuses them with --floor)
NOT_ON_FLOOR = ("speed", "road", "drum_freq")
FLOOR_ALLOWED = ("iso7096:EM1..EM9, sine:F_HZ:AMP_MPS2 (0 < F_HZ < 500, 0 <= AMP_MPS2 <= 1000) or a regular "
                 "CSV/.npy floor file")


def _floor_ok(v: str) -> bool:
    """True when `v` is a --floor SOURCE roller_plant accepts (a file: regular or not there yet)."""
    if v.startswith("iso7096:"):
        return v[8:] in FLOOR_CLASSES
    if v.startswith("sine:"):
        parts = v[5:].split(":")
        try:
            f_hz, amp_mps2 = (float(x) for x in parts)
        except ValueError:
            return False
        return 0 < f_hz < 500 and 0 <= amp_mps2 <= 1000
    return len(v) > 0 and "\0" not in v and _regular_or_missing(v)


#: parameter -> (plant option, python type, check, allowed-range text)
PARAMS = {
    "seat": ("--seat", str, lambda v: v in SEATS, "one of " + ", ".join(SEATS)),
    "controller": ("--controller", str, lambda v: v in CONTROLLERS, "one of " + ", ".join(CONTROLLERS)),
    "transport": (None, str, lambda v: v in TRANSPORTS, "one of " + ", ".join(TRANSPORTS)),
    "duration": ("--duration", float, lambda v: 0 < v <= 36000, "0 < duration <= 36000 s"),
    "seed": ("--seed", int, lambda v: 0 <= v <= seed_max(),
             f"integer 0 <= seed <= {seed_max():g}, the plant's sim.seed"),
    # ranges = roller_plant's own (sim.speed_mps, seat.mass_kg), so a sweep fails here, not in every run
    "speed": ("--speed", float, lambda v: 0.1 <= v <= 10, "0.1 <= speed <= 10 m/s"),
    "driver_mass": ("--driver-mass", float, lambda v: 30 <= v <= 200, "30 <= driver_mass <= 200 kg"),
    "road": ("--road", str, lambda v: v in ROADS, "one of A..H, paper"),
    "drum_freq": ("--drum-freq", float, lambda v: 0 <= v <= 100, "0 <= drum_freq <= 100 Hz"),
    "config": ("--config", str, lambda v: len(v) > 0 and "\0" not in v and _regular_or_missing(v),
               "a regular TOML file, not a device, FIFO or folder: each run reads it again"),
    "profile": ("--profile", str, lambda v: v in PROFILES, "one of " + ", ".join(PROFILES)),
    "floor": ("--floor", str, _floor_ok, FLOOR_ALLOWED),
}
OPTIONS = {"mode": ("grid", "zip"), "keep_csv": bool, "skip_s": float}
#: most values one range table may expand to (a typo such as step = 1e-9 must not exhaust memory)
MAX_RANGE_VALUES = 100_000


class SpecError(ValueError):
    """A bad sweep spec; the message names file, line and field."""


@dataclass(frozen=True)
class Run:
    """One plant run: CLI parameters plus ``--set`` overrides (sorted, hashable)."""

    params: tuple  # ((name, value), ...) sorted by name
    sets: tuple = ()  # ((key, value), ...) sorted by key

    @property
    def p(self) -> dict:
        return dict(self.params)

    @property
    def s(self) -> dict:
        return dict(self.sets)

    def canonical(self) -> dict:
        """A JSON-able dict that identifies the run (used for the run id)."""
        return {"params": {k: v for k, v in self.params}, "set": {k: v for k, v in self.sets}}

    def run_id(self, salt: str = "") -> str:
        """16 hex digits of SHA-256 over the canonical JSON (+ salt, e.g. the plant binary's hash)."""
        blob = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":")) + salt
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def label(self) -> str:
        """Short human-readable label, e.g. ``seat=sas driver_mass=60``."""
        parts = [f"{k}={v}" for k, v in self.params]
        parts += [f"{k}={format_value(v)}" for k, v in self.sets]
        return " ".join(parts)


@dataclass
class Spec:
    """A parsed sweep spec: the runs in spec order, and the options."""

    runs: list = field(default_factory=list)
    keep_csv: bool = False
    skip_s: float = 0.0
    source: str = "<dict>"


def format_value(v) -> str:
    """Plant CLI text of a value: shortest round-trip floats, lists comma-joined, bools lower-case."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return ",".join(format_value(x) for x in v)
    if isinstance(v, float):
        return repr(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)
    return str(v)


def _line_of(text: str, key: str) -> int:
    """1-based line where ``key`` is defined in the TOML text (0 if not found)."""
    pat = re.compile(r'^\s*("?)' + re.escape(key) + r'\1\s*=', re.M)
    m = pat.search(text)
    return text.count("\n", 0, m.start()) + 1 if m else 0


def expand_range(v, where: str) -> list:
    """Values of a swept parameter: a list as given, or ``{start, stop, step}`` / ``{start, stop, num}``.

    Ranges include ``stop`` (within 1e-9 of a step); values are rounded to 12 significant digits so
    that 1.0 + 9*0.5 prints as 5.5, not 5.499999999.
    """
    if isinstance(v, list):
        if not v:
            raise SpecError(f"{where}: empty list")
        return v
    if isinstance(v, dict):
        keys = set(v)

        def num(k):
            x = v[k]
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                raise SpecError(f"{where}: range '{k}' must be a finite number, got {x!r}")
            return float(x)

        if keys == {"start", "stop", "step"}:
            a, b, h = (num(k) for k in ("start", "stop", "step"))
            if h <= 0 or b < a:
                raise SpecError(f"{where}: need step > 0 and stop >= start (got {v})")
            n = int(math.floor((b - a) / h + 1e-9)) + 1
            if n > MAX_RANGE_VALUES:
                raise SpecError(f"{where}: the range has {n} values (allowed <= {MAX_RANGE_VALUES}); check step")
            vals = [a + i * h for i in range(n)]
        elif keys == {"start", "stop", "num"}:
            a, b = num("start"), num("stop")
            n = v["num"]
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_RANGE_VALUES:
                raise SpecError(f"{where}: num must be an integer 1..{MAX_RANGE_VALUES}, got {n!r}")
            vals = [a + (b - a) * i / (n - 1) for i in range(n)] if n > 1 else [a]
        else:
            raise SpecError(f"{where}: a range is {{start, stop, step}} or {{start, stop, num}} (got keys {sorted(keys)})")
        return [float(f"{x:.12g}") for x in vals]
    raise SpecError(f"{where}: a swept value must be a list or a range table")


def _check_param(name: str, value, where: str):
    if name not in PARAMS:
        raise SpecError(f"{where}: unknown parameter '{name}' (known: {', '.join(PARAMS)}, or a [*.set] table)")
    _, typ, ok, allowed = PARAMS[name]
    try:
        if typ is int and (isinstance(value, bool) or (isinstance(value, float) and not value.is_integer())):
            raise TypeError
        if typ is str and not isinstance(value, str):
            raise TypeError
        v = typ(value)
    except (TypeError, ValueError):
        raise SpecError(f"{where}: '{name}' must be {typ.__name__} ({allowed}), got {value!r}") from None
    if not ok(v):
        raise SpecError(f"{where}: '{name}' = {value!r} out of range ({allowed})")
    return v


def _check_set_value(key: str, value, where: str):
    if not re.fullmatch(r"[A-Za-z0-9_.]+", key):
        raise SpecError(f"{where}: bad --set key '{key}' (letters, digits, '_' and '.')")
    items = value if isinstance(value, list) else [value]
    for x in items:
        if isinstance(x, (dict, list)) or not isinstance(x, (int, float, str, bool)):
            raise SpecError(f"{where}: --set value of '{key}' must be a number, string, bool or a list of them")
        if isinstance(x, float) and not math.isfinite(x):
            raise SpecError(f"{where}: --set value of '{key}' must be finite, got {x!r}")
        if isinstance(x, str) and (not x or x != x.strip() or any(c in x for c in "\0\n\r,=")):
            raise SpecError(f"{where}: --set value of '{key}' {x!r}: non-empty, no surrounding blanks, "
                            f"no ',', '=' or line breaks")
    _check_plant_range(key, value, where)
    return value


def _check_plant_range(key: str, value, where: str) -> None:
    """A ``set`` value of a key in the plant's table: of its kind (number, integer, bool) and in its range."""
    row = plant_table().get(key)
    if row is None or row[0] == "CHOICE":       # other keys (fuzzy.*) and names: the plant checks them
        return
    kind, lo, hi = row
    if kind == "BOOL":
        if not isinstance(value, bool):
            raise SpecError(f"{where}: --set value of '{key}' must be true or false, got {value!r}")
        return
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not number or (kind == "INT" and not float(value).is_integer()):
        raise SpecError(f"{where}: --set value of '{key}' must be {'an integer' if kind == 'INT' else 'a number'} "
                        f"in [{lo:g}, {hi:g}], got {value!r}")
    if not lo <= value <= hi:
        raise SpecError(f"{where}: --set value of '{key}' = {value!r} out of range (the plant's [{lo:g}, {hi:g}])")


#: the run keys a SIL transport passes on (:func:`seat_toolkit.experiment.runner.sil_args`: tools/sil's options,
#: ``driver_mass`` as the plant's ``--set seat.mass_kg``; every ``set`` key too); ``controller`` only as
#: ``firmware``, which is what the SIL runs
SIL_KEYS = ("seat", "duration", "seed", "transport", "controller", "profile", "floor", "driver_mass")
SIL_ALLOWED = "seat, duration, seed, profile, floor, driver_mass, controller = \"firmware\" and [*.set] keys"


def _check_sil_run(p: dict, source: str, where) -> None:
    """A run with a SIL transport (``sil-lcm`` / ``sil-vcan``, tools/sil): only :data:`SIL_KEYS`, the firmware
    controller and a semi-active seat; else :class:`SpecError` naming the key (``where(key)``: file, line, table)."""
    tr = p.get("transport", "plant")
    if tr == "plant":
        return
    extra = sorted(set(p) - set(SIL_KEYS))
    if extra:
        raise SpecError(f"{where(extra[0])}: transport {tr} (tools/sil) takes only {SIL_ALLOWED}, not {extra[0]}")
    if p.get("controller", "firmware") != "firmware":
        raise SpecError(f"{where('controller')}: transport {tr} (tools/sil) runs the firmware: controller "
                        f"must be \"firmware\" or absent, got {p['controller']!r}")
    if p["seat"] not in SEMI_ACTIVE:
        raise SpecError(f"{source}: transport {tr} needs a semi-active seat (sas, sas_qzss), got {p['seat']}")


def make_run(params: dict, sets: dict | None = None) -> Run:
    """Normalise one run: drop the controller for passive seats (it has no meaning there), sort keys."""
    params = dict(params)
    if params.get("seat") in ("ps", "ps_qzss"):
        params.pop("controller", None)
    if params.get("transport") == "plant":
        params.pop("transport")
    return Run(tuple(sorted(params.items())), tuple(sorted((sets or {}).items())))


def build_runs(doc: dict, text: str = "", source: str = "<dict>") -> Spec:
    """Expand a parsed spec document into runs (de-duplicated, spec order kept).

    Raises
    ------
    SpecError
        naming ``source:line`` and the field for every problem.
    """
    def where(key: str, table: str) -> str:
        line = _line_of(text, key) if text else 0
        return f"{source}:{line}: [{table}] {key}" if line else f"{source}: [{table}] {key}"

    unknown = set(doc) - {"fixed", "vary", "options"}
    if unknown:
        raise SpecError(f"{source}: unknown table(s) {sorted(unknown)} (allowed: fixed, vary, options)")
    for t in ("fixed", "vary", "options"):
        if not isinstance(doc.get(t, {}), dict):
            raise SpecError(f"{source}:{_line_of(text, t) if text else 0}: '{t}' must be a table ([{t}])")
    for t in ("fixed", "vary"):
        if not isinstance(doc.get(t, {}).get("set", {}), dict):
            raise SpecError(f"{source}: '{t}.set' must be a table ([{t}.set])")
    fixed = dict(doc.get("fixed", {}))
    vary = dict(doc.get("vary", {}))
    opts = dict(doc.get("options", {}))
    fixed_set = fixed.pop("set", {}) or {}
    vary_set = vary.pop("set", {}) or {}

    fixed_p = {}
    for k, v in fixed.items():
        name = k.replace("-", "_")
        fixed_p[name] = _check_param(name, v, where(k, "fixed"))
    fixed_s = {k: _check_set_value(k, v, where(k, "fixed.set")) for k, v in fixed_set.items()}

    axes = []  # (kind, name, values)
    for k, v in vary.items():
        name = k.replace("-", "_")
        w = where(k, "vary")
        vals = [_check_param(name, x, w) for x in expand_range(v, w)]
        if name in fixed_p:
            raise SpecError(f"{w}: '{name}' is both fixed and varied")
        axes.append(("p", name, vals))
    for k, v in vary_set.items():
        w = where(k, "vary.set")
        if k in fixed_s:
            raise SpecError(f"{w}: '{k}' is both fixed and varied")
        vals = expand_range(v, w) if isinstance(v, dict) else v
        if not isinstance(vals, list) or not vals:
            raise SpecError(f"{w}: a swept --set value must be a non-empty list or a range table")
        axes.append(("s", k, [_check_set_value(k, x, w) for x in vals]))

    for k in opts:
        if k not in OPTIONS:
            raise SpecError(f"{where(k, 'options')}: unknown option (allowed: {', '.join(OPTIONS)})")
    mode = opts.get("mode", "grid")
    if mode not in OPTIONS["mode"]:
        raise SpecError(f"{where('mode', 'options')}: mode must be grid or zip, got {mode!r}")
    keep_csv = opts.get("keep_csv", False)
    if not isinstance(keep_csv, bool):
        raise SpecError(f"{where('keep_csv', 'options')}: keep_csv must be true or false")
    skip_s = opts.get("skip_s", 0.0)
    if not isinstance(skip_s, (int, float)) or isinstance(skip_s, bool) or skip_s < 0:
        raise SpecError(f"{where('skip_s', 'options')}: skip_s must be a number >= 0 s")

    if mode == "zip" and axes:
        n = {len(a[2]) for a in axes}
        if len(n) != 1:
            raise SpecError(f"{source}: [options] mode = \"zip\" needs all [vary] lists of equal length, got {sorted(n)}")
        combos = list(zip(*[a[2] for a in axes]))
    else:
        combos = list(itertools.product(*[a[2] for a in axes]))

    runs, seen = [], set()
    for combo in combos:
        p, s = dict(fixed_p), dict(fixed_s)
        for (kind, name, _), val in zip(axes, combo):
            (p if kind == "p" else s)[name] = val
        if "seat" not in p:
            raise SpecError(f"{source}: no 'seat' given in [fixed] or [vary] (one of {', '.join(SEATS)})")
        if "floor" in p and set(p) & set(NOT_ON_FLOOR):
            raise SpecError(f"{source}: floor (the seat bench) takes no {', '.join(sorted(set(p) & set(NOT_ON_FLOOR)))}"
                            f" (allowed without {', '.join(NOT_ON_FLOOR)})")
        _check_sil_run(p, source, lambda k: where(k, "fixed" if k in fixed_p else "vary"))
        r = make_run(p, s)
        if r not in seen:
            seen.add(r)
            runs.append(r)
    return Spec(runs=runs, keep_csv=keep_csv, skip_s=float(skip_s), source=source)


def load_spec(path: str | Path) -> Spec:
    """Read and expand a sweep spec file; raises :class:`SpecError` (file/line/field) on bad input."""
    path = Path(path)
    if path.is_dir():
        raise SpecError(f"{path}: is a folder, expected a TOML sweep spec")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise SpecError(f"{path}: cannot read ({e.strerror})") from None
    except UnicodeDecodeError as e:
        raise SpecError(f"{path}: not a UTF-8 text file (byte {e.start}); a sweep spec is TOML") from None
    if "\0" in text:
        raise SpecError(f"{path}:{text.count(chr(10), 0, text.index(chr(0))) + 1}: NUL byte; a sweep spec is TOML text")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: {e}") from None
    return build_runs(doc, text, str(path))
