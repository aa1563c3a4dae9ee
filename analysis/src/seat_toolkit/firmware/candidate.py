"""The fixed-point firmware for any rule table: one FCL's candidate builds (plant, SIL ECU, Cortex-M4 image).

Usage
-----
    from seat_toolkit.firmware import candidate
    c = candidate.build("firmware/config/seat_fuzzy_tuned_sas.fcl", targets=("plant", "image"))
    c.spec_hash   # FUZZY_SPEC_HASH16 of the tables (what the firmware reports in SEAT_ECU_STATUS)
    c.plant       # a roller_plant whose --controller firmware runs exactly that FCL's fixed-point tables
    c.image       # the STM32F405 seat_ecu.elf built from them (c.ecu: the host SIL ECU seat_ecu_sil)

    python -m seat_toolkit.firmware.candidate FCL [--targets plant,ecu,eval,image,emu] [--path TARGET]

The tables are ``tools/fuzzygen FCL --out-dir DIR``'s output; the firmware is compiled from them through the
CMake cache variable ``SEAT_FUZZY_TABLES_DIR`` (firmware/core/CMakeLists.txt). Targets:

``plant``  ``roller_plant`` (its float controller's default spec is the same table, in double precision)
``ecu``    ``seat_ecu_sil``, the host SIL ECU
``eval``   ``seat_fuzzy_eval``, the controller surface of the fixed-point core (and ``--reference``)
``image``  ``seat_ecu.elf`` (+ ``.hex``, ``.bin``, ``.map``) for the STM32F405, the image ``tools/flash`` writes
``emu``    ``seat_emu_fuzzy.elf``, the Cortex-M4 build of the same fuzzy core for qemu's mps2-an386 (test image 1
           of firmware/port/mps2_an386: C_semi of a vector file)

Cache: ``build/candidates/<h>/`` (``$SEAT_CANDIDATES_DIR`` relocates it), ``<h>`` the first 16 hex digits of
the SHA-256 of the FCL's bytes: ``spec.fcl`` (the bytes built), ``tables/``, ``export/`` (.fis, .fll),
``bin/``, ``image/`` and one stamp ``<target>.json`` per target, written last. A target is complete when its
stamp names the current source fingerprint (the SHA-256 of the sources compiled into it: firmware/, plant_sim/,
cmake/, the top CMake files, tools/seat_fuzzy_eval/ and the generator seat_toolkit.fcl; not the docs, not the
checked-in specs and tables) and its files exist; a complete target is returned without building anything. A
failed build writes no stamp, so nothing of it looks complete.

Why one shared build tree per platform (``build/candidates/.trees/host``, ``.../cortex-m4``): the tree is
configured once with the release (or cortex-m4) preset's flags and ``SEAT_FUZZY_TABLES_DIR`` fixed to a
staging folder; a candidate copies its tables there and ninja recompiles only what includes them (the fuzzy
core, its double reference, the ECU application, the firmware fingerprint, the plant's controller.cpp) and
relinks (the release link-time optimisation included). Measured on the 2-core build host (load 6 to 13),
roller_plant: 31 CPU s (27 user + 4 system, 60 s wall) for a fresh per-candidate tree, 8.6 to 9.5 CPU s (13 to
32 s wall) for a candidate in the shared tree; the image 0.3 CPU s; a cached candidate 0.04 CPU s. The price:
candidate builds are serialised by one lock (``build/candidates/.lock``), which also makes concurrent callers
safe. Not chosen: the same tree without the release build type (no LTO, no AVX2: ``codegen`` sse2) relinks a
candidate in 1.3 CPU s and gives bit-identical records at the same run time (0.11 to 0.18 s wall for 120 s of
sas_qzss, either build); kept the release flags so that a candidate plant is the release plant but for its
tables (the same ``codegen`` as the release records it is compared with), at 8 CPU s more per candidate.

Errors: :class:`CandidateError` with ``exit_code`` 2 for a bad FCL (fuzzygen's one line) or target, 1 for a
failed build (the line names the build log).
"""
from __future__ import annotations

import dataclasses
import fcntl
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from seat_toolkit.cli_parser import Parser
from seat_toolkit.experiment import paths
from seat_toolkit.files import copy_atomic, write_atomic

#: target -> (platform tree, CMake target, files built in <tree>/bin, folder in the candidate)
TARGETS = {
    "plant": ("host", "roller_plant", ("roller_plant",), "bin"),
    "ecu": ("host", "seat_ecu_sil", ("seat_ecu_sil",), "bin"),
    "eval": ("host", "seat_fuzzy_eval", ("seat_fuzzy_eval",), "bin"),
    "image": ("cortex-m4", "seat_ecu", ("seat_ecu.elf", "seat_ecu.hex", "seat_ecu.bin", "seat_ecu.map"), "image"),
    "emu": ("cortex-m4", "seat_emu_fuzzy", ("seat_emu_fuzzy.elf",), "image"),
}
#: target -> the Candidate field of its path
FIELDS = {"plant": "plant", "ecu": "ecu", "eval": "fuzzy_eval", "image": "image", "emu": "emu"}
#: platform tree -> the configure preset whose flags it uses
PRESETS = {"host": "release", "cortex-m4": "cortex-m4"}
#: the sources a candidate build compiles (folders and files relative to the top); see the module docstring
SOURCE_PARTS = ("firmware", "plant_sim", "cmake", "CMakeLists.txt", "CMakePresets.json", "tools/seat_fuzzy_eval",
                "analysis/src/seat_toolkit/fcl")
#: parts of SOURCE_PARTS that do not go into a candidate build
SOURCE_EXCLUDED = ("firmware/config", "firmware/core/tables")
_HASH_RE = re.compile(r"^#define FUZZY_SPEC_HASH16 0x([0-9A-Fa-f]{4})u$", re.MULTILINE)


class CandidateError(Exception):
    """A candidate cannot be built: ``str(err)`` is one line; ``exit_code`` 2 bad input, 1 build failed."""

    def __init__(self, message: str, exit_code: int):
        super().__init__(message)
        self.exit_code = exit_code


@dataclasses.dataclass(frozen=True)
class Candidate:
    """One FCL's firmware builds (the paths of the targets built so far; None for a target not built).

    Attributes
    ----------
    spec_hash : int
        FUZZY_SPEC_HASH16 of the FCL's tables (0..65535), the SpecHash the firmware reports.
    fcl : Path
        The FCL as given (resolved).
    dir : Path
        The candidate's cache folder ``build/candidates/<h>/``.
    fcl_sha256 : str
        Hex SHA-256 of the FCL's bytes.
    plant, ecu, fuzzy_eval, image, emu : Path or None
        ``roller_plant``, ``seat_ecu_sil``, ``seat_fuzzy_eval``, ``seat_ecu.elf``, ``seat_emu_fuzzy.elf`` of that
        table.
    """

    spec_hash: int
    fcl: Path
    dir: Path
    fcl_sha256: str
    plant: Path | None = None
    ecu: Path | None = None
    fuzzy_eval: Path | None = None
    image: Path | None = None
    emu: Path | None = None

    @property
    def tables(self) -> Path:
        """The folder of the generated ``fuzzy_tables.{h,c}``."""
        return self.dir / "tables"


def candidates_dir() -> Path:
    """The cache: ``$SEAT_CANDIDATES_DIR`` or ``build/candidates`` of the checkout."""
    return Path(os.environ.get("SEAT_CANDIDATES_DIR") or paths.ROOT / "build" / "candidates")


def source_sha256(root: Path | None = None) -> str:
    """Hex SHA-256 over the paths and bytes of the sources a candidate build compiles (:data:`SOURCE_PARTS`).

    Parameters
    ----------
    root : Path, optional
        The checkout (default :data:`seat_toolkit.experiment.paths.ROOT`).
    """
    root = root or paths.ROOT
    h = hashlib.sha256()
    files = []
    for part in SOURCE_PARTS:
        p = root / part
        files += [p] if p.is_file() else sorted(q for q in p.rglob("*") if q.is_file())
    for f in files:
        rel = f.relative_to(root).as_posix()
        if (f.suffix == ".md" or "__pycache__" in f.parts
                or any(rel.startswith(x + "/") for x in SOURCE_EXCLUDED)):
            continue
        h.update(rel.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def _read_fcl(fcl: Path) -> bytes:
    if fcl.is_dir():
        raise CandidateError(f"{fcl}: is a folder, expected an FCL file", 2)
    try:
        return fcl.read_bytes()
    except OSError as err:
        raise CandidateError(f"{fcl}: cannot read: {err.strerror or err}", 2) from None


def _stamp_ok(cdir: Path, target: str, source: str) -> bool:
    try:
        stamp = json.loads((cdir / f"{target}.json").read_text())
    except (OSError, ValueError):
        return False
    folder = cdir / TARGETS[target][3]
    return (isinstance(stamp, dict) and stamp.get("source_sha256") == source
            and all((folder / n).is_file() for n in TARGETS[target][2]))


def _candidate(fcl: Path, cdir: Path, sha: str, source: str) -> Candidate:
    header = (cdir / "tables" / "fuzzy_tables.h").read_text()
    m = _HASH_RE.search(header)
    if not m:
        raise CandidateError(f"{cdir / 'tables' / 'fuzzy_tables.h'}: no FUZZY_SPEC_HASH16 line", 1)
    built = {FIELDS[t]: cdir / TARGETS[t][3] / TARGETS[t][2][0] for t in TARGETS if _stamp_ok(cdir, t, source)}
    return Candidate(spec_hash=int(m.group(1), 16), fcl=fcl, dir=cdir, fcl_sha256=sha, **built)



def generate_tables(fcl: Path) -> dict:
    """``tools/fuzzygen FCL`` into a temporary folder: {file name: bytes} of ``fuzzy_tables.{h,c}``, .fis, .fll.

    Raises CandidateError with fuzzygen's one line (exit_code 2) for a rejected FCL; nothing is written.
    """
    with tempfile.TemporaryDirectory(prefix="seat-candidate-") as tmp:
        p = subprocess.run([str(paths.fuzzygen_path()), str(fcl), "--out-dir", tmp, "--export-dir", tmp],
                           capture_output=True, text=True)
        if p.returncode != 0:
            lines = p.stderr.strip().splitlines() or [f"fuzzygen exited {p.returncode}"]
            raise CandidateError(lines[-1], 2 if p.returncode == 2 else 1)
        return {f.name: f.read_bytes() for f in sorted(Path(tmp).iterdir())}


def _store_tables(cdir: Path, files: dict, data: bytes) -> None:
    """The generated files into ``cdir/tables`` and ``cdir/export``, the FCL's bytes as ``cdir/spec.fcl``."""
    for sub in ("tables", "export"):
        (cdir / sub).mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        write_atomic(cdir / ("tables" if name.startswith("fuzzy_tables.") else "export") / name, text)
    write_atomic(cdir / "spec.fcl", data)


def _run_logged(cmd: list, log: Path, what: str) -> None:
    with open(log, "a") as f:
        f.write(f"$ {' '.join(cmd)}\n")
        f.flush()
        rc = subprocess.run(cmd, cwd=paths.ROOT, stdout=f, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        raise CandidateError(f"candidate: {what} failed (exit {rc}); log: {log}", 1)


def _build_tree(platform: str, tables: Path, cmake_targets: list, source: str) -> Path:
    """Configure (when new or the sources changed) and build ``cmake_targets`` in the shared tree of a platform.

    The tree's staging tables are replaced only when they differ, so ninja rebuilds only what they change.
    Returns the tree's folder.
    """
    trees = candidates_dir() / ".trees"
    tree, staging = trees / platform, trees / f"{platform}-tables"
    staging.mkdir(parents=True, exist_ok=True)
    for name in ("fuzzy_tables.h", "fuzzy_tables.c"):
        new = (tables / name).read_bytes()
        old = staging / name
        if not old.is_file() or old.read_bytes() != new:
            write_atomic(old, new)
    log = trees / f"{platform}.log"
    log.write_text("")
    mark = trees / f"{platform}.source"
    configured = (tree / "build.ninja").is_file() and mark.is_file() and mark.read_text() == source
    if not configured:
        _run_logged(["cmake", "--preset", PRESETS[platform], "-B", str(tree), "-DSEAT_BUILD_TESTS=OFF",
                     f"-DSEAT_FUZZY_TABLES_DIR={staging}"], log, f"configuring {tree}")
        mark.write_text(source)
    _run_logged(["cmake", "--build", str(tree), "-j2", "--target", *cmake_targets], log,
                f"building {', '.join(cmake_targets)} in {tree}")
    return tree


def _build_targets(cdir: Path, sha: str, spec_hash: int, todo: list, source: str) -> None:
    for platform in PRESETS:
        mine = [t for t in todo if TARGETS[t][0] == platform]
        if not mine:
            continue
        tree = _build_tree(platform, cdir / "tables", sorted({TARGETS[t][1] for t in mine}), source)
        for t in mine:
            folder = cdir / TARGETS[t][3]
            folder.mkdir(exist_ok=True)
            (cdir / f"{t}.json").unlink(missing_ok=True)
            for name in TARGETS[t][2]:
                copy_atomic(tree / "bin" / name, folder / name)
            stamp = {"target": t, "fcl_sha256": sha, "spec_hash16": spec_hash, "source_sha256": source,
                     "files": list(TARGETS[t][2]), "built_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
            write_atomic(cdir / f"{t}.json", (json.dumps(stamp, indent=1) + "\n").encode())


def build(fcl_path, *, targets=("plant",)) -> Candidate:
    """The firmware builds of one FCL, from the cache or built now (idempotent; safe for concurrent callers).

    Parameters
    ----------
    fcl_path : str or Path
        The controller spec (IEC 61131-7 FCL, the subset ``tools/fuzzygen`` takes).
    targets : str or iterable of str
        Any of ``"plant"``, ``"ecu"``, ``"eval"``, ``"image"``, ``"emu"`` (:data:`TARGETS`).

    Returns
    -------
    Candidate
        With the paths of the requested targets (and of any other target already complete).

    Raises
    ------
    CandidateError
        A bad FCL or target (``exit_code`` 2; fuzzygen's one line for the FCL) or a failed build (1).
    """
    fcl = Path(fcl_path).resolve()
    targets = list(dict.fromkeys((targets,) if isinstance(targets, str) else targets))
    bad = [t for t in targets if t not in TARGETS]
    if bad or not targets:
        raise CandidateError(f"candidate: unknown target '{bad[0] if bad else ''}' "
                             f"(allowed: {', '.join(sorted(TARGETS))})", 2)
    data = _read_fcl(fcl)
    sha = hashlib.sha256(data).hexdigest()
    cdir = candidates_dir() / sha[:16]
    source = source_sha256()
    if all(_stamp_ok(cdir, t, source) for t in targets):
        return _candidate(fcl, cdir, sha, source)
    files = generate_tables(fcl)  # a bad FCL: its one line, nothing written
    if _read_fcl(fcl) != data:
        raise CandidateError(f"{fcl}: changed while its tables were generated; build again", 1)
    candidates_dir().mkdir(parents=True, exist_ok=True)
    with open(candidates_dir() / ".lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        todo = [t for t in targets if not _stamp_ok(cdir, t, source)]  # another caller may have built them
        if todo:
            cdir.mkdir(exist_ok=True)
            _store_tables(cdir, files, data)
            spec_hash = _candidate(fcl, cdir, sha, source).spec_hash
            _build_targets(cdir, sha, spec_hash, todo, source)
    return _candidate(fcl, cdir, sha, source)


def main(argv: list[str] | None = None) -> int:
    """``python -m seat_toolkit.firmware.candidate``: build one FCL's candidate, print its targets' paths."""
    ap = Parser(prog="candidate", description=__doc__.split("\n\n")[0],
                epilog="prints 'spec_hash16 0xHHHH' and one 'TARGET PATH' line per target built (with --path: "
                       "only that target's path); exit codes: 0 built or cached, 1 the build failed (the line "
                       "names its log), 2 a bad FCL (fuzzygen's line) or option (one line on stderr).")
    ap.add_argument("fcl", type=Path, help="the FCL (controller spec)")
    ap.add_argument("--targets", default=None,
                    help=f"comma-separated, of {', '.join(sorted(TARGETS))} (default plant, or --path's)")
    ap.add_argument("--path", choices=sorted(TARGETS), default=None,
                    help="print only this target's path (it is built too)")
    a = ap.parse_args(argv)
    targets = [t for t in (a.targets or ("" if a.path else "plant")).split(",") if t]
    if a.path and a.path not in targets:
        targets.append(a.path)
    try:
        c = build(a.fcl, targets=targets)
    except CandidateError as err:
        sys.stderr.write(f"{err}\n")
        return err.exit_code
    if a.path:
        print(getattr(c, FIELDS[a.path]))
        return 0
    print(f"spec_hash16 0x{c.spec_hash:04X}")
    for t in sorted(TARGETS):
        p = getattr(c, FIELDS[t])
        if p is not None:
            print(f"{t} {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
