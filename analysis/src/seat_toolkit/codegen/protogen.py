"""Regenerate all generated wire-contract code from its sources (one command: ``tools/protogen``).

Sources (hand-written, checked in):
  firmware/protocol/seat_ecu.dbc     the CAN contract (one source of truth)
  plant_sim/plant_record.toml        the plant's output record (CSV/.npy columns, LCM plant state; one source)
  firmware/protocol/sil_harness.dbc  the SIL harness frames 0x7F0..0x7F3 (not part of the contract)
  firmware/port/host/sil_step.lcm    the SIL harness clock type on LCM (its C code is built by CMake)

Generated (checked in, marked generated, never edit by hand):
  firmware/protocol/generated/seat_can.{h,c}     cantools generate_c_source --no-floating-point-numbers
  firmware/protocol/generated/seat_frames.{h,c}  the frame builders/decoders of every message (saturation to
                                                 the declared ranges, cantools pack/unpack, E2E of seat_e2e.c)
  firmware/protocol/generated/seat_lcm_map.{h,c} frame <-> LCM mirror type of every message (host only)
  firmware/protocol/seat_bus.lcm                 LCM mirror of every DBC message (raw signal values)
  firmware/protocol/seat_plant.lcm               the plant-state LCM type, from plant_record.toml (not CAN)
  plant_sim/src/plant_record.h                   struct plant::Outputs, the column names, the CSV header, the
                                                 row function of the CSV and .npy writers, the LCM field copy
  analysis/src/seat_toolkit/logs/plant_record.py   PLANT_COLUMNS (the Python column list)
  firmware/protocol/generated/lcm/c/             lcm-gen -c   (both .lcm files)
  firmware/protocol/generated/lcm/cpp/           lcm-gen -x
  firmware/protocol/generated/lcm/python/        lcm-gen -p   (package `seat_lcm`, with `sil_step_t`)
  firmware/protocol/generated/seat_ecu_sil.dbc   seat_ecu.dbc + sil_harness.dbc merged by cantools: decodes
                                                 every frame of a SIL bus log (cantools decode ... < log)

The repository it reads and writes is the checkout this module lives in (the toolkit is installed editable
from analysis/, so that is four folders above this file), or the one given with --root.

Usage:
  tools/protogen            regenerate in place (written to a temp dir first, then moved)
  tools/protogen --check    exit 1 and list the stale files if the tree differs from a fresh generation

Exit codes: 0 ok / up to date, 1 stale (--check), 2 bad input or a generator failed.
"""
from __future__ import annotations

import filecmp
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from ..files import refusal, write_atomic
from ..cli_parser import Parser
from .bus_lcm import render_bus_lcm, render_sil_dbc
from .frames_c import render_frames_c, render_frames_h
from .lcm_map_c import render_lcm_map_c, render_lcm_map_h
from .names import GenError
from .record import RECORD_REL, load_record, render_plant_lcm, render_record_h, render_record_py

DBC_REL = "firmware/protocol/seat_ecu.dbc"
HARNESS_DBC_REL = "firmware/protocol/sil_harness.dbc"
SIL_STEP_LCM_REL = "firmware/port/host/sil_step.lcm"
GEN_REL = "firmware/protocol/generated"
BUS_LCM_REL = "firmware/protocol/seat_bus.lcm"
PLANT_LCM_REL = "firmware/protocol/seat_plant.lcm"
RECORD_H_REL = "plant_sim/src/plant_record.h"
RECORD_PY_REL = "analysis/src/seat_toolkit/logs/plant_record.py"
SIL_DBC_NAME = "seat_ecu_sil.dbc"
DB_NAME = "seat_can"
SOURCES = (DBC_REL, RECORD_REL, HARNESS_DBC_REL, SIL_STEP_LCM_REL)

#: Paths (relative to the top) that this generator owns and rewrites completely.
OUT_FILES = [BUS_LCM_REL, PLANT_LCM_REL, RECORD_H_REL, RECORD_PY_REL]
OUT_DIRS = [GEN_REL]

README = """# GENERATED -- do not edit

Everything below this folder is written by `tools/protogen` (`python -m seat_toolkit.codegen.protogen`);
the ctest `Protocol.GeneratedUpToDate` (`tools/protogen --check`) fails when it is stale.

Generated from `../seat_ecu.dbc`:
- `seat_can.{h,c}`: the bit packing of every message (cantools generate_c_source).
- `seat_frames.{h,c}`: the frame builders and decoders of every message (`seat_<message>_frame_build`,
  `_decode`, the `seat_<message>_msg_t` structs, the `SEAT_CAN_ID_*` and `SEAT_E2E_DATA_ID_*` constants):
  each builder saturates every field to the signal's declared range (e.g. EcuMode 0..2, FaultBits 0..127,
  CSemi 0..3000 N.s/m = raw 0..48000) and packs with `seat_can.c`; the E2E data IDs are the DBC attribute
  `E2EDataId`. Flashed into the ECU (host and Cortex-M4); written to pass cppcheck's MISRA C:2012 addon
  (`cppcheck --addon=misra --std=c11 -I firmware/protocol -I firmware/protocol/generated
  firmware/protocol/generated/seat_frames.c` reports nothing in `seat_frames.{h,c}`; only cantools'
  `seat_can.h`, as it comes, has unused macros).
- `seat_lcm_map.{h,c}`: frame <-> LCM mirror type of every message (host only: the SIL's LCM transport).
- lcm-gen C, C++ and Python types (`lcm/`) from the `.lcm` files beside the DBC (generated too:
  `seat_bus.lcm` from the DBC, `seat_plant.lcm` from `plant_sim/plant_record.toml`) and, Python only, the SIL
  harness type `sil_step_t` from `firmware/port/host/sil_step.lcm`.
- `seat_ecu_sil.dbc`: the contract merged with `../sil_harness.dbc` to decode SIL bus logs:
  `cantools decode firmware/protocol/generated/seat_ecu_sil.dbc < bus.candump.log`.

Not generated (hand-written in `..`, because the DBC does not describe it): the frame type and the E2E
protection in `seat_e2e.{h,c}` (CRC-8 SAE J1850 over the data ID and bytes 1..7, the alive counter 0..14 and
the receiver's counter check), the ECU modes and fault bits in `seat_protocol.h` (the umbrella header), and
the LCM channel names in `seat_lcm_channels.h` (host only).
"""


def default_root() -> Path:
    """The checkout this module lives in: analysis/src/seat_toolkit/codegen/ -> four folders up."""
    return Path(__file__).resolve().parents[4]


def run(cmd: list[str]) -> None:
    """Run a generator; on failure raise GenError with its output."""
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        last = (res.stdout + res.stderr).strip().splitlines()[-1:] or [""]
        raise GenError(f"command failed ({res.returncode}): {' '.join(cmd)}: {last[0]}")


def find_lcm_gen() -> str:
    """lcm-gen from the project venv (PyPI wheel lcm==1.5.3), else from PATH."""
    cand = Path(sys.executable).parent / "lcm-gen"
    if cand.exists():
        return str(cand)
    found = shutil.which("lcm-gen")
    if not found:
        raise GenError("lcm-gen not found (run tools/bootstrap: PyPI lcm==1.5.3)")
    return found


def load_dbc(root: Path):
    """The contract, strictly parsed."""
    import cantools  # imported here so --help works without the venv

    try:
        return cantools.database.load_file(str(root / DBC_REL), strict=True)
    except Exception as exc:  # cantools raises several types; all mean a bad DBC
        raise GenError(f"{DBC_REL}: {exc}") from exc


def generate_cantools(root: Path, gen: Path) -> None:
    """cantools' C codec, with its time stamp replaced so the output is reproducible."""
    run([sys.executable, "-m", "cantools", "generate_c_source", "--no-floating-point-numbers",
         "--database-name", DB_NAME, "-o", str(gen), str(root / DBC_REL)])
    for name in (f"{DB_NAME}.h", f"{DB_NAME}.c"):
        p = gen / name
        text = re.sub(r"(generated by cantools version [0-9.]+)[^\n.]*?( [A-Z][a-z]{2} [A-Z][a-z]{2} +\d+ "
                      r"[0-9:]+ \d{4})?\.",
                      r"\1 by tools/protogen from firmware/protocol/seat_ecu.dbc -- DO NOT EDIT.", p.read_text(),
                      count=1)
        p.write_text(text)


def generate_lcm(root: Path, stage: Path) -> None:
    """lcm-gen C, C++ and Python types of the two .lcm files (and, Python only, the harness type)."""
    lcm_gen = find_lcm_gen()
    lcm_out = stage / GEN_REL / "lcm"
    for sub in ("c", "cpp", "python"):
        (lcm_out / sub).mkdir(parents=True)
    inputs = [str(stage / BUS_LCM_REL), str(stage / PLANT_LCM_REL)]
    run([lcm_gen, "-c", "--c-cpath", str(lcm_out / "c"), "--c-hpath", str(lcm_out / "c"), *inputs])
    run([lcm_gen, "-x", "--cpp-std", "c++11", "--cpp-hpath", str(lcm_out / "cpp"), *inputs])
    run([lcm_gen, "-p", "--ppath", str(lcm_out / "python"), *inputs, str(root / SIL_STEP_LCM_REL)])


def generate(root: Path, stage: Path) -> None:
    """Write every generated file below ``stage`` (mirroring the repository layout)."""
    db = load_dbc(root)
    rec = load_record(root / RECORD_REL)
    gen = stage / GEN_REL
    gen.mkdir(parents=True)
    generate_cantools(root, gen)
    texts = {
        f"{GEN_REL}/seat_frames.h": render_frames_h(db),
        f"{GEN_REL}/seat_frames.c": render_frames_c(db),
        f"{GEN_REL}/seat_lcm_map.h": render_lcm_map_h(db),
        f"{GEN_REL}/seat_lcm_map.c": render_lcm_map_c(db),
        BUS_LCM_REL: render_bus_lcm(db),
        PLANT_LCM_REL: render_plant_lcm(rec),
        RECORD_H_REL: render_record_h(rec),
        RECORD_PY_REL: render_record_py(rec),
        f"{GEN_REL}/{SIL_DBC_NAME}": render_sil_dbc(root / DBC_REL, root / HARNESS_DBC_REL, root),
        f"{GEN_REL}/README.md": README,
    }
    for rel, text in texts.items():
        (stage / rel).parent.mkdir(parents=True, exist_ok=True)
        (stage / rel).write_text(text)
    generate_lcm(root, stage)


def tree_files(root: Path) -> set[str]:
    """Relative paths of the generator-owned files that exist below ``root``."""
    files = {f for f in OUT_FILES if (root / f).is_file()}
    for d in OUT_DIRS:
        base = root / d
        if base.is_dir():
            files |= {str(p.relative_to(root)) for p in base.rglob("*")
                      if p.is_file() and "__pycache__" not in p.parts}
    return files


def report_stale(stale: list[str], extra: list[str]) -> int:
    """--check: list what differs; 1 when something does, else 0."""
    for f in stale:
        print(f"stale: {f}")
    for f in extra:
        print(f"not generated any more: {f}")
    if stale or extra:
        print("protogen: generated code is out of date; run tools/protogen and commit the result")
        return 1
    return 0


def replace(root: Path, stage: Path, want: set[str], extra: list[str]) -> None:
    """Write each file via temp + rename, then remove the files no longer generated."""
    for f in sorted(want):
        write_atomic(root / f, (stage / f).read_bytes(), mode=None, make_dirs=True)
    for f in extra:
        (root / f).unlink()


def regenerate(root: Path, check: bool) -> int:
    """Generate into a temporary folder, then compare (--check) or replace the tree's files."""
    for rel in SOURCES:
        if not (root / rel).is_file():
            raise GenError(f"{rel}: missing source file")
    load_record(root / RECORD_REL)  # bad input in the record: one line, exit 2, before anything is generated
    with tempfile.TemporaryDirectory(prefix="protogen-") as tmp:
        stage = Path(tmp)
        generate(root, stage)
        want, have = tree_files(stage), tree_files(root)
        stale = sorted(f for f in want if f not in have or not filecmp.cmp(stage / f, root / f, shallow=False))
        extra = sorted(have - want)
        if check:
            code = report_stale(stale, extra)
            if code == 0:
                print(f"protogen: {len(want)} generated files up to date")
            return code
        refused = next(((f, why) for f in sorted(want) if (why := refusal(root / f))), None)
        if refused:                     # a link, folder or FIFO where a generated file goes: nothing written
            raise GenError(f"{refused[0]}: {refused[1]}")
        replace(root, stage, want, extra)
        print(f"protogen: wrote {len(want)} files ({len(stale)} changed, {len(extra)} removed)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Command line: ``protogen [--check] [--root DIR]``; returns the exit status."""
    ap = Parser(prog="protogen", description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="only report whether the checked-in files are stale")
    ap.add_argument("--root", type=Path, default=None,
                    help="the repository to read and write (default: the checkout this module is installed "
                         "from, editable: four folders above seat_toolkit/codegen/protogen.py)")
    args = ap.parse_args(argv)
    root = (args.root or default_root()).resolve()
    if not (root / "firmware" / "protocol").is_dir():
        return ap.fail(f"{root}: not a checkout of the project (no firmware/protocol; give --root DIR)")
    try:
        return regenerate(root, args.check)
    except GenError as exc:
        return ap.fail(str(exc))


if __name__ == "__main__":
    sys.exit(main())
