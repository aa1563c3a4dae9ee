"""fuzzygen: IEC 61131-7 FCL (the subset the seat ECU runs) -> firmware tables, .fis and .fll.

Usage
-----
    tools/fuzzygen [FCL] [--out-dir DIR] [--export-dir DIR] [--check]

Every checked-in spec ``firmware/config/<stem>.fcl`` has its tables in ``firmware/core/tables/<stem>/``
(the CMake cache variable ``SEAT_FUZZY_SPEC=<stem>`` picks the one a firmware image is built from).
Without FCL, every ``firmware/config/*.fcl`` is generated (or, with ``--check``, checked). Writes
``DIR/fuzzy_tables.h`` and ``DIR/fuzzy_tables.c`` (default DIR ``firmware/core/tables/<stem>`` for a
spec in ``firmware/config/``; an FCL elsewhere needs ``--out-dir``) and the exports ``<stem>.fis``
(MATLAB) and ``<stem>.fll`` (fuzzylite) into ``--export-dir`` (default: beside the FCL). ``--check``
writes nothing and exits 1 when any of those files differs from what would be generated (stale).

Exit codes: 0 ok, 1 stale (``--check``) or an output not written, 2 the FCL is rejected (``file:line: message``
on stderr) or an output folder/file is bad.

The subset: one FUNCTION_BLOCK; VAR_INPUT ``e``, ``ec``; VAR_OUTPUT ``c_semi`` (REAL); FUZZIFY /
DEFUZZIFY blocks with ``RANGE := (lo .. hi);`` and 5 ``TERM name := (x, mu) ...;`` point lists that
form a Ruspini partition of triangles; ``METHOD : COG``; one RULEBLOCK with ``AND : MIN``,
``ACT : MIN``, ``ACCU : MAX`` and exactly the 25 rules ``IF e IS a AND ec IS b THEN c_semi IS c``.
Only the standard library is used; the FCL reader is the library module ``seat_toolkit.fcl``.  The launcher
is ``tools/fuzzygen`` (``python -m seat_toolkit.fcl.fuzzygen``); the default paths are the checkout's (the
package installed editable from it).
"""
from __future__ import annotations

import argparse
import binascii
import os
import sys
from pathlib import Path

from seat_toolkit import fcl as fcl_lib
from seat_toolkit import files as atomic
from seat_toolkit.cli_parser import Parser
from seat_toolkit.files import WriteFailed
from seat_toolkit.fcl import (  # noqa: F401  (re-exported: tests and tools use fuzzygen.<name>)
    IN_TERMS, INPUT_LSB, INPUT_UNIT, INPUTS, OUT_LSB, OUT_TERMS, OUTPUT, Fcl, FclError, Rule, Spec, Term, Tok,
    Variable, check_partition, tokenize)

#: The checkout this module lives in (analysis/src/seat_toolkit/fcl/ -> the top): the generated files name
#: their FCL relative to it, and the defaults below are its folders.
TOP = Path(__file__).resolve().parents[4]

CONFIG_DIR = TOP / "firmware" / "config"
DEFAULT_FCL = CONFIG_DIR / "seat_fuzzy.fcl"
TABLES_DIR = TOP / "firmware" / "core" / "tables"


# ----------------------------------------------------------------------------------------------------
# Firmware tables
# ----------------------------------------------------------------------------------------------------
def recip_uq1_31(width: int) -> int:
    """round(2^31 / width): the reciprocal that turns (x - c_i) into a UQ1.15 membership via >> 16."""
    return (2 * (1 << 31) + width) // (2 * width)


Q30 = 1 << 30
#: the final division's rounding may cost at most 4 LSB = 0.25 N*s/m (half the issue's 0.5 N*s/m budget)
MAX_DIV_ERR_Q4 = 4.0


def output_tables(c_q4: list[int]) -> dict:
    """Constants of the closed-form centroid (fuzzy.c), q4 units relative to c_0, and their bounds.

    Half-widths L_k = c_k - c_(k-1), R_k = c_(k+1) - c_k (L_0 = R_4 = 0), U_k = c_k - c_0, pair width
    D_k = c_(k+1) - c_k. Coefficients (fuzzy.c: A = sum a_g G - sum a_h H, M = sum m_g G + m_p P -
    sum m_h H, G, P, H in Q30):  a_g = 12 (L+R), m_g = 12 U (L+R), m_p = 4 (R^2 - L^2), a_h = 6 D,
    m_h = 3 D (2U + D). ``shift`` S: A and M are rounded to 32 bits by >> S (S >= 32, so that
    the bound of M >> S < 2^31; S <= 33 keeps the true M below 2^64); ``a_min_shifted`` is a lower bound
    of A >> S and ``div_err_q4`` the resulting worst-case rounding of the division (<= MAX_DIV_ERR_Q4).
    ``fits`` says whether all of that holds.
    """
    d = [c_q4[k + 1] - c_q4[k] for k in range(4)]
    u = [c_q4[k] - c_q4[0] for k in range(5)]
    left = [0] + d
    right = d + [0]
    lr = [left[k] + right[k] for k in range(5)]
    a_g = [12 * lr[k] for k in range(5)]
    m_g = [12 * u[k] * lr[k] for k in range(5)]
    m_p = [4 * (right[k] ** 2 - left[k] ** 2) for k in range(5)]
    a_h = [6 * d[k] for k in range(4)]
    m_h = [3 * d[k] * (2 * u[k] + d[k]) for k in range(4)]
    # upper bounds of the true A and M (the subtracted overlaps only reduce them)
    a_bound = sum(x * Q30 for x in a_g)
    m_bound = sum(m_g[k] * Q30 + max(m_p[k], 0) * Q30 for k in range(5))
    # smallest S >= 32 with (bound + 2^(S-1)) >> S < 2^31 (rounded to 32 bits; the high word when S = 32)
    shift = 32
    while max(m_bound, a_bound) + (1 << (shift - 1)) >= 1 << (shift + 31):
        shift += 1
    # A >= the largest single clipped set; some term has w >= 1/2: G(1/2) = 3/4 -> 12 lr * 3/4
    a_min_shifted = (min(a_g) * 3 * Q30 // 4) >> shift
    # worst-case rounding error of the final division, q4: 1/2 (quotient) + offset_max / 2 a32 (a32 rounding)
    err_q4 = 0.5 + 0.5 * (c_q4[4] - c_q4[0]) / max(a_min_shifted, 1)
    fits = (max(a_g + m_g + a_h + m_h) < 1 << 32 and max(abs(x) for x in m_p) < 1 << 31
            and shift <= 33 and err_q4 <= MAX_DIV_ERR_Q4)
    return {"d": d, "lr": lr, "a_g": a_g, "m_g": m_g, "m_p": m_p, "a_h": a_h, "m_h": m_h,
            "m_bound": m_bound, "shift": shift, "a_min_shifted": a_min_shifted, "div_err_q4": err_q4,
            "fits": fits}


def crc16_ccitt_false(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0): ``binascii.crc_hqx`` from
    0xFFFF. Check '123456789' = 0x29B1."""
    return binascii.crc_hqx(data, 0xFFFF)


def canonical(spec: Spec) -> str:
    """The canonical text the spec hash covers: the integer codes the firmware runs and the rule table."""
    return ("e_um=" + ",".join(map(str, spec.codes["e"])) +
            ";ec_10umps=" + ",".join(map(str, spec.codes["ec"])) +
            ";c_semi_q4=" + ",".join(map(str, spec.codes[OUTPUT])) +
            ";rule=" + "".join(str(x) for row in spec.rule for x in row))


def spec_hash16(spec: Spec) -> int:
    """FUZZY_SPEC_HASH16: CRC-16/CCITT-FALSE of canonical(spec) (ASCII)."""
    return crc16_ccitt_false(canonical(spec).encode("ascii"))


def _rel(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(TOP))
    except ValueError:
        return str(path)


def _c_double(x: float) -> str:
    s = repr(float(x))
    return s if ("." in s or "e" in s) else s + ".0"


def _inp_init(cs: list[int]) -> str:
    rec = [recip_uq1_31(cs[i + 1] - cs[i]) for i in range(4)]
    return "{{" + ", ".join(map(str, cs)) + "}, {" + ", ".join(f"{r}u" for r in rec) + "}}"


def emit_header(spec: Spec, src: str) -> str:
    """Text of fuzzy_tables.h."""
    c = spec.codes
    t = output_tables(c[OUTPUT])

    def inp(v: str) -> str:
        return _inp_init(c[v])

    def arr(xs: list[int], signed: bool = False) -> str:
        return "{" + ", ".join(str(x) if signed else f"{x}u" for x in xs) + "}"

    out_init = ("{" + ", ".join([arr(c[OUTPUT]), arr(t["a_g"]), arr(t["m_g"]), arr(t["m_p"], True), arr(t["a_h"]),
                                 arr(t["m_h"])]) + "}")
    rule_init = ", ".join("{" + ", ".join(f"{x}u" for x in row) + "}" for row in spec.rule)
    h = spec_hash16(spec)
    out_min = c[OUTPUT][0]
    out_max = c[OUTPUT][4]
    rows = ", ".join("{" + ", ".join(map(str, row)) + "}" for row in spec.rule)
    return f"""/* GENERATED by tools/fuzzygen from {src} -- DO NOT EDIT.
 * Regenerate: tools/fuzzygen {src}
 * A ctest (fuzzygen_tables_fresh) fails when this file is stale. */
/// @file fuzzy_tables.h
/// Constant tables of the fixed-point fuzzy controller (fuzzy.c) and, as initialiser macros, the
/// same spec in SI units for the host reference (fuzzy_ref.c). Function block: {spec.name}.
/// The table types and the objects' declarations: firmware/core/fuzzy_table_types.h.
#ifndef SEAT_FUZZY_TABLES_H
#define SEAT_FUZZY_TABLES_H

#include <stdint.h>

#include "fuzzy_table_types.h"  /* the table types and objects, shared by every spec (hand-written) */

/// uint16 hash of the spec that runs: CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of the ASCII text
/// "{canonical(spec)}"
#define FUZZY_SPEC_HASH16 0x{h:04X}u

/// Universe of e, LSB 1 um (inputs are clamped to it).
#define FUZZY_E_MIN_UM ({c['e'][0]})
#define FUZZY_E_MAX_UM ({c['e'][4]})
/// Universe of ec, LSB 10 um/s (inputs are clamped to it).
#define FUZZY_EC_MIN_10UMPS ({c['ec'][0]})
#define FUZZY_EC_MAX_10UMPS ({c['ec'][4]})
/// Output universe of C_semi, Q12.4 (1/16 N*s/m).
#define FUZZY_OUT_MIN_Q4 ({out_min}u)
#define FUZZY_OUT_MAX_Q4 ({out_max}u)
/// Attainable centroid range (Q12.4): [c_0 + (c_1 - c_0)/3, c_4 - (c_4 - c_3)/3], the centroids of the
/// right-angled end sets alone; the step saturates its result to it.
#define FUZZY_OUT_ATTAIN_MIN_Q4 ({round(out_min + (c[OUTPUT][1] - out_min) / 3)}u)
#define FUZZY_OUT_ATTAIN_MAX_Q4 ({round(out_max - (out_max - c[OUTPUT][3]) / 3)}u)
/// Returned if no rule fires (cannot happen with a Ruspini partition): the FCL's DEFAULT, else the
/// universe's midpoint.
#define FUZZY_OUT_DEFAULT_Q4 ({spec.default_q4}u)

/// The spec in SI units (initialisers for fuzzy_ref_spec_t; host reference only).
#define FUZZY_SPEC_E_CENTRES_M {{{', '.join(_c_double(x) for x in spec.centres['e'])}}}
#define FUZZY_SPEC_EC_CENTRES_MPS {{{', '.join(_c_double(x) for x in spec.centres['ec'])}}}
#define FUZZY_SPEC_OUT_CENTRES_NSPM {{{', '.join(_c_double(x) for x in spec.centres[OUTPUT])}}}
#define FUZZY_SPEC_RULE {{{rows}}}

/// Area and moment (64-bit) are rounded to 32 bits by >> FUZZY_OUT_SHIFT before the one division.
#define FUZZY_OUT_SHIFT {t['shift']}u

/// Table initialisers (fuzzy.c keeps its own static copies so the compiler can fold them).
#define FUZZY_TABLE_E_INIT {inp('e')}
#define FUZZY_TABLE_EC_INIT {inp('ec')}
#define FUZZY_TABLE_OUT_INIT {out_init}
#define FUZZY_RULE_INIT {{{rule_init}}}

#endif  /* SEAT_FUZZY_TABLES_H */
"""


def emit_source(spec: Spec, src: str) -> str:
    """Text of fuzzy_tables.c (the tables as linkable objects, for tests and tools)."""
    rule_cmt = "\n".join((f" *   ec={IN_TERMS[j]:2s}: " + " ".join(f"{OUT_TERMS[x]:2s}" for x in spec.rule[j])).rstrip()
                         for j in range(5))
    return f"""/* GENERATED by tools/fuzzygen from {src} -- DO NOT EDIT.
 * Regenerate: tools/fuzzygen {src} */
#include "fuzzy_tables.h"

const fuzzy_input_table_t fuzzy_table_e = FUZZY_TABLE_E_INIT;
const fuzzy_input_table_t fuzzy_table_ec = FUZZY_TABLE_EC_INIT;
const fuzzy_output_table_t fuzzy_table_out = FUZZY_TABLE_OUT_INIT;

/* rule[ec][e], columns e = NB NS Z PS PB:
{rule_cmt}
 */
const uint8_t fuzzy_rule[5][5] = FUZZY_RULE_INIT;
"""


# ----------------------------------------------------------------------------------------------------
# Exports
# ----------------------------------------------------------------------------------------------------
def _g(x: float) -> str:
    return f"{x:.10g}"


def emit_fll(spec: Spec, resolution: int = 1000) -> str:
    """The controller in fuzzylite's FLL (fuzzylite 6). End sets are Ramps (shoulders)."""
    lines = [f"# GENERATED by tools/fuzzygen -- DO NOT EDIT", f"Engine: {spec.name}"]

    def terms(cs: list[float], names: tuple[str, ...]) -> list[str]:
        out = [f"  term: {names[0]} Ramp {_g(cs[1])} {_g(cs[0])}"]
        for i in range(1, 4):
            out.append(f"  term: {names[i]} Triangle {_g(cs[i - 1])} {_g(cs[i])} {_g(cs[i + 1])}")
        out.append(f"  term: {names[4]} Ramp {_g(cs[3])} {_g(cs[4])}")
        return out

    for v in INPUTS:
        cs = spec.centres[v]
        lines += [f"InputVariable: {v}", "  enabled: true", f"  range: {_g(cs[0])} {_g(cs[4])}",
                  "  lock-range: true"] + terms(cs, IN_TERMS)
    cs = spec.centres[OUTPUT]
    lines += [f"OutputVariable: {OUTPUT}", "  enabled: true", f"  range: {_g(cs[0])} {_g(cs[4])}",
              "  lock-range: false", "  aggregation: Maximum", f"  defuzzifier: Centroid {resolution}",
              f"  default: {_g(spec.default_q4 * OUT_LSB)}", "  lock-previous: false"] + terms(cs, OUT_TERMS)
    lines += ["RuleBlock: rules", "  enabled: true", "  conjunction: Minimum", "  disjunction: Maximum",
              "  implication: Minimum", "  activation: General"]
    for j in range(5):
        for i in range(5):
            lines.append(f"  rule: if e is {IN_TERMS[i]} and ec is {IN_TERMS[j]} then {OUTPUT} is "
                         f"{OUT_TERMS[spec.rule[j][i]]}")
    return "\n".join(lines) + "\n"


def emit_fis(spec: Spec) -> str:
    """The controller as a MATLAB Fuzzy Logic Toolbox .fis.

    The .fis format has no input saturation, so the input end sets are trapmf shoulders open to -inf / inf
    (MATLAB and fuzzylite both read ``inf``): outside the universe every membership equals the one at the
    nearest bound, which is what the firmware computes after clamping its inputs.  The output's end sets
    are degenerate trimf shoulders (the centroid only integrates over the output range)."""
    lines = ["% GENERATED by tools/fuzzygen -- DO NOT EDIT", "[System]", f"Name='{spec.name}'",
             "Type='mamdani'", "Version=2.0", "NumInputs=2", "NumOutputs=1", "NumRules=25",
             "AndMethod='min'", "OrMethod='max'", "ImpMethod='min'", "AggMethod='max'",
             "DefuzzMethod='centroid'"]

    def var(section: str, name: str, cs: list[float], names: tuple[str, ...], saturate: bool) -> None:
        lines.extend(["", f"[{section}]", f"Name='{name}'", f"Range=[{_g(cs[0])} {_g(cs[4])}]", "NumMFs=5"])
        for i in range(5):
            a = cs[max(i - 1, 0)]
            c = cs[min(i + 1, 4)]
            if saturate and i == 0:
                lines.append(f"MF{i + 1}='{names[i]}':'trapmf',[-inf -inf {_g(cs[0])} {_g(cs[1])}]")
            elif saturate and i == 4:
                lines.append(f"MF{i + 1}='{names[i]}':'trapmf',[{_g(cs[3])} {_g(cs[4])} inf inf]")
            else:
                lines.append(f"MF{i + 1}='{names[i]}':'trimf',[{_g(a)} {_g(cs[i])} {_g(c)}]")

    var("Input1", "e", spec.centres["e"], IN_TERMS, True)
    var("Input2", "ec", spec.centres["ec"], IN_TERMS, True)
    var("Output1", OUTPUT, spec.centres[OUTPUT], OUT_TERMS, False)
    lines.extend(["", "[Rules]"])
    for j in range(5):
        for i in range(5):
            lines.append(f"{i + 1} {j + 1}, {spec.rule[j][i] + 1} (1) : 1")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------------------------------
def outputs(spec: Spec, fcl: Path, out_dir: Path, export_dir: Path) -> dict[Path, str]:
    """All generated files (path -> text) for one FCL."""
    src = _rel(fcl)
    stem = fcl.stem
    return {
        out_dir / "fuzzy_tables.h": emit_header(spec, src),
        out_dir / "fuzzy_tables.c": emit_source(spec, src),
        export_dir / f"{stem}.fll": emit_fll(spec),
        export_dir / f"{stem}.fis": emit_fis(spec),
    }


#: Longest file-name component most file systems take (ext4, tmpfs, xfs: NAME_MAX = 255 bytes).
NAME_MAX_BYTES = 255


def check_out_dirs(dirs: dict[str, Path]) -> str | None:
    """The problem with an output folder (exists but is not a folder, has a file on its path, a name
    component over :data:`NAME_MAX_BYTES` bytes, cannot be looked at), or None."""
    for flag, d in dirs.items():
        if str(d) == "":
            return f"{flag} '': not a folder name"
        long = [c for c in d.parts if len(os.fsencode(c)) > NAME_MAX_BYTES]
        if long:
            return (f"{flag}: a path component is {len(os.fsencode(long[0]))} bytes long "
                    f"(allowed: 1..{NAME_MAX_BYTES} bytes): {long[0][:40]}...")
        try:
            for p in [d, *d.parents]:
                if p.exists() or p.is_symlink():
                    if not p.is_dir():
                        return (f"{flag} {d}: {'is' if p == d else f'{p} is'} not a folder"
                                f"{' (a file or device)' if p == d else ''}")
                    break
        except OSError as err:
            return f"{flag} {d}: {err.strerror or err}"
    return None


def write_target(path: Path) -> Path:
    """The file written for the output `path`: itself, or the file a symlink there points to (the link is
    kept and its target replaced)."""
    return atomic.write_target(path, follow_link=True)


def target_problem(paths) -> str | None:
    """Why one of the output files cannot be replaced (it is, or links to, a folder, FIFO, device or socket:
    never replaced), or None."""
    for path in paths:
        why = atomic.refusal(path, follow_link=True)
        if why:
            return f"{path}: {why}"
    return None


def write_all(outputs_by_path: dict[Path, str]) -> None:
    """Write every file or none (:func:`seat_toolkit.files.write_set`); a symlink is followed to its target
    (see :func:`write_target`).

    Raises
    ------
    OSError
        Before any rename (nothing changed).
    WriteFailed
        A rename failed; the message names the file and says whether the old set was restored.
    """
    atomic.write_set(outputs_by_path, follow_links=True)


def _path(text: str) -> Path:
    if not text:
        raise argparse.ArgumentTypeError("'' is not a path")
    return Path(text)


def checked_in_fcls() -> list[Path]:
    """The checked-in specs ``firmware/config/*.fcl``, sorted by name."""
    return sorted(CONFIG_DIR.glob("*.fcl"))


def default_out_dir(fcl: Path) -> Path | None:
    """``firmware/core/tables/<stem>`` for a spec in ``firmware/config/``, else None (``--out-dir`` needed)."""
    try:
        in_config = fcl.resolve().parent == CONFIG_DIR.resolve()
    except OSError:
        in_config = False
    return TABLES_DIR / fcl.stem if in_config else None


def output_problem(c_q4: list[int]) -> str | None:
    """Why the firmware's centroid cannot hold the output partition ``c_q4`` (Q12.4), or None."""
    if output_tables(c_q4)["fits"]:
        return None
    return ("output partition overflows the centroid's Q formats (uint32 / int32 coefficients, 64-bit moment "
            "sum, division rounding <= 0.25 N*s/m): narrow the universe or make neighbouring widths more even")


def validate(f: Fcl) -> Spec:
    """:func:`seat_toolkit.fcl.validate` with the firmware's fixed-point check of the output partition."""
    return fcl_lib.validate(f, output_problem)


def load(path: Path) -> Spec:
    """Parse and validate an FCL file for the firmware. Raises FclError (line set) or OSError."""
    return fcl_lib.load(path, output_problem)


def process(fcl: Path, out_dir: Path | None, export_dir: Path | None, check: bool) -> int:
    """Generate (or check) one FCL's files; exit code 0 ok, 1 stale, 2 rejected."""
    if fcl.is_dir():
        print(f"{fcl}: is a folder, expected an FCL file", file=sys.stderr)
        return 2
    out_dir = out_dir or default_out_dir(fcl)
    if out_dir is None:
        print(f"{fcl}: not in firmware/config/: pass --out-dir DIR for its tables", file=sys.stderr)
        return 2
    try:
        spec = load(fcl)
    except FclError as err:
        print(f"{fcl}:{err.line}: {err.message}", file=sys.stderr)
        return 2
    except (OSError, UnicodeDecodeError) as err:
        print(f"{fcl}: cannot read: {err}", file=sys.stderr)
        return 2
    problem = check_out_dirs({"--out-dir": out_dir, "--export-dir": export_dir or fcl.parent})
    if problem:
        print(f"fuzzygen: {problem}", file=sys.stderr)
        return 2
    files = outputs(spec, fcl, out_dir, export_dir or fcl.parent)
    problem = target_problem(files)
    if problem:
        print(f"fuzzygen: {problem}", file=sys.stderr)
        return 2
    if check:
        stale = [p for p, t in files.items() if not p.exists() or p.read_text(encoding="utf-8") != t]
        for p in stale:
            print(f"fuzzygen: stale: {_rel(p)} (run: tools/fuzzygen {_rel(fcl)})", file=sys.stderr)
        return 1 if stale else 0
    changed = {p: t for p, t in files.items() if not p.is_file() or p.read_text(encoding="utf-8") != t}
    try:
        write_all(changed)
    except WriteFailed as err:
        print(f"fuzzygen: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        print(f"fuzzygen: cannot write {err.filename or ''}: {err.strerror or err} (nothing written)", file=sys.stderr)
        return 1
    print(f"fuzzygen: {_rel(fcl)} -> {', '.join(_rel(p) for p in files)} "
          f"(FUZZY_SPEC_HASH16 0x{spec_hash16(spec):04X})")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = Parser(prog="fuzzygen", description=__doc__.split("\n\n")[0],
                epilog="exit codes: 0 ok, 1 stale (--check) or an output could not be written (one line saying "
                       "what is on disk), 2 the FCL is rejected or an argument/output folder/output file is bad "
                       "(one line on stderr; nothing written). An output that is a symlink is followed: its "
                       "regular target file is replaced and the link kept; an output that is (or links to) a "
                       "folder, FIFO or device is refused.")
    ap.add_argument("fcl", nargs="?", type=_path, default=None,
                    help="FCL file (default: every firmware/config/*.fcl)")
    ap.add_argument("--out-dir", type=_path, default=None,
                    help="where fuzzy_tables.{h,c} go (default firmware/core/tables/<stem>)")
    ap.add_argument("--export-dir", type=_path, default=None, help="where .fis/.fll go (default: beside FCL)")
    ap.add_argument("--check", action="store_true", help="exit 1 if any generated file is stale")
    a = ap.parse_args(argv)
    if a.fcl is not None:
        return process(a.fcl, a.out_dir, a.export_dir, a.check)
    if a.out_dir is not None or a.export_dir is not None:
        print("fuzzygen: --out-dir/--export-dir need an FCL argument", file=sys.stderr)
        return 2
    fcls = checked_in_fcls()
    if not fcls:
        print(f"fuzzygen: no *.fcl in {_rel(CONFIG_DIR)}", file=sys.stderr)
        return 2
    codes = [process(f, None, None, a.check) for f in fcls]
    return max(codes)


if __name__ == "__main__":
    sys.exit(main())
