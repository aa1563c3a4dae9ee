"""tools/bench target: instructions per fuzzy step and per application tick on the emulated Cortex-M4.

Instruction counts (measured): qemu-system-arm -M mps2-an386 runs firmware/port/mps2_an386's bench image
with ``-icount shift=S``: every guest instruction advances virtual time by exactly 2^S ns, and the image
reads SysTick (processor clock, 40 ns per count) right before and after ONE call of the function under
test (icount.c). With S = 8 one instruction is 6.4 counts, so a single call is resolved to the
instruction: n = round(counts * 40 / 2^S) - overhead, the overhead measured with a 1-instruction stub.
Verified in every run (1) on callees of known length (stub = 1, nop10 = 10, loop n = 2n + 2 instructions)
and (2) against a second, independent count: gdb-multiarch single-steps a few of the same calls through
qemu's gdbstub (one stepi = one instruction) and must agree exactly. Any disagreement aborts the bench.

Cycles (estimated): the single-stepped traces (the worst fuzzy input, a NORMAL tick, a status tick, a
sensor frame) are priced with the Cortex-M4 TRM's instruction timings: 1 cycle by default; loads 2
(LDRD 3); stores 1 typical / 2 pessimistic; push/pop/ldm/stm 1 + N; taken branches and PC writes + P
pipeline refill (P = 2 typical, 3 pessimistic); MLA/MLS/SMLAL/UMLAL 2; UDIV/SDIV 7 typical / 12
(its maximum) pessimistic. Flash: typical = warm ART cache (0 wait states); pessimistic = cold cache,
5 wait states per 16-byte flash line the call touches. Their cycles-per-instruction ratio scales the
worst-case instruction counts to cycles at the STM32F405's 168 MHz, and to a share of the 1 ms period.
The MCU's CAN driver (can_bxcan.c) is measured in the same image against RAM stand-ins for its registers
and added per received/sent frame ("+ STM32 CAN driver"); exception entry/exit (12 + 10 cycles per
interrupt) is added in cycles; the TIM6 handler's few lines of glue (main.c) are not measured.

Usage: tools/bench target [--shift S] [--grid N] [--random N] [--no-build] [--gdb-calls K] [--cross-dir D]
Writes out/bench/target.json (temp file + rename).
"""
import json
import re
import socket
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from seat_toolkit import files
from seat_toolkit.cli_parser import Parser
from seat_toolkit.experiment.paths import ROOT as TOP
from seat_toolkit.firmware.emulator import EXIT_TIMEOUT, run_qemu, wait_port


SYSTICK_NS = 40.0  # MPS2: 25 MHz processor clock
MCU_HZ = 168e6     # STM32F405 SYSCLK (firmware/port/stm32f405/board.h)
PERIOD_S = 1e-3
FLASH_WS = 5       # STM32F405 at 168 MHz, 2.7..3.6 V (RM0090 Table 10)
GOAL_FUZZY = 300
#: the benchmark's record (written through a temporary name and a rename; a link, folder or FIFO there is refused)
TARGET_JSON = TOP / "out/bench/target.json"
GOAL_TICK = 1000
MODES = {0: "INIT", 1: "NORMAL", 2: "FAILSAFE"}
TRACED_TICKS = (60, 61, 100)  # NORMAL, NORMAL, NORMAL + status frames
TRACED_FRAME = 60


def build(no_build: bool, cross_dir: Path) -> tuple:
    """Build the cortex-m4 bench image and the host script generator; return their paths."""
    image = cross_dir / "bin/seat_emu_bench.elf"
    gen = TOP / "build/release/bin/seat_target_gen_script"
    if not no_build:
        for cmd in (["cmake", "--preset", "cortex-m4"], ["cmake", "--build", "--preset", "cortex-m4", "-j2"],
                    ["cmake", "--preset", "release"],
                    ["cmake", "--build", "--preset", "release", "-j2", "--target", "seat_target_gen_script"]):
            subprocess.run(cmd, cwd=TOP, check=True, stdout=subprocess.DEVNULL)
    for p in (image, gen):
        if not p.exists():
            sys.exit(f"bench target: {p} missing (run without --no-build)")
    return image, gen


def to_instructions(counts: int, shift: int) -> float:
    """SysTick counts -> instructions (unrounded)."""
    return counts * SYSTICK_NS / float(1 << shift)


def calibrate(lines: list, shift: int) -> tuple:
    """Check the known-length callees; return the harness overhead (instructions) and the checks.

    Raises SystemExit when a callee is not measured exactly (method not trustworthy).
    """
    known = {"stub": lambda a: 1, "nop10": lambda a: 10, "loop": lambda a: 2 * a + 2}
    raw = [(w[1], int(w[2]), to_instructions(int(w[3]), shift)) for w in lines if w[0] == "calib"]
    overhead = round(next(x for name, _, x in raw if name == "stub")) - 1
    checks = []
    for name, arg, x in raw:
        n = round(x) - overhead
        checks.append({"callee": name, "arg": arg, "expected": known[name](arg), "measured": n,
                       "raw_instructions": round(x, 3),
                       "ok": n == known[name](arg) and abs(x - round(x)) < 0.25})
    bad = [c for c in checks if not c["ok"]]
    if bad:
        sys.exit(f"bench target: instruction-count calibration FAILED: {bad}")
    return overhead, checks


def summary(xs: list) -> dict:
    return {"n": len(xs), "min": min(xs), "mean": round(statistics.fmean(xs), 2), "max": max(xs)}


GDB_SCRIPT = r"""
import gdb, json
gdb.execute("set pagination off")
gdb.execute("set confirm off")
gdb.execute("target remote localhost:%(port)d")
want = %(want)s            # function -> sorted hit numbers (1-based) to trace
calls = []

def trace():
    ret = int(gdb.parse_and_eval("$lr")) & ~1
    pcs = []
    while True:
        pc = int(gdb.parse_and_eval("$pc"))
        if pc == ret:
            return pcs
        pcs.append(pc)
        gdb.execute("stepi", to_string=True)

bps = {}
for fn in want:
    bps[int(gdb.parse_and_eval("(unsigned)&" + fn)) & ~1] = [fn, 0, gdb.Breakpoint("*" + fn, internal=True)]
while any(want.values()):
    gdb.execute("continue", to_string=True)
    pc = int(gdb.parse_and_eval("$pc"))
    if pc not in bps:
        break
    ent = bps[pc]
    ent[1] += 1
    if want[ent[0]] and ent[1] == want[ent[0]][0]:
        want[ent[0]].pop(0)
        calls.append({"fn": ent[0], "hit": ent[1], "pcs": trace()})
    if not want[ent[0]]:
        ent[2].delete()
        del bps[pc]
open("%(out)s", "w").write(json.dumps(calls))
gdb.execute("kill")
"""


def gdb_trace(image: Path, work: Path, shift: int, vectors: bytes, want: dict) -> list:
    """Single-step chosen calls through qemu's gdbstub with gdb-multiarch.

    Parameters
    ----------
    image : Path
        The bench image.
    work : Path
        Scratch directory holding script.bin; gdbvec.bin is written there.
    shift : int
        icount shift (same machine configuration as the counting run).
    vectors : bytes
        The fuzzy vector file of this run (int16 pairs) - only these are evaluated.
    want : dict
        Function name -> list of 1-based call numbers to trace.

    Returns
    -------
    list of dict
        {"fn", "hit", "pcs"}: the address of every instruction executed in the call, in order.
    """
    (work / "gdbvec.bin").write_bytes(vectors)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sh = "enable=on,target=native,arg=seat_emu_bench.elf,arg=gdbvec.bin,arg=script.bin,arg=gdb_out.txt"
    q = subprocess.Popen(["qemu-system-arm", "-M", "mps2-an386", "-cpu", "cortex-m4", "-nographic", "-monitor",
                          "none", "-serial", "none", "-semihosting-config", sh, "-icount",
                          f"shift={shift},align=off,sleep=off", "-gdb", f"tcp:127.0.0.1:{port}", "-S",
                          "-kernel", str(image)], cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_port(port)
        script = work / "step.py"
        script.write_text(GDB_SCRIPT % {"port": port, "want": json.dumps(want), "out": work / "gdb.json"})
        subprocess.run(["gdb-multiarch", "-q", "-batch", "-nx", "-x", str(script), str(image)], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=1200)
        return json.loads((work / "gdb.json").read_text())
    finally:
        q.kill()
        q.wait()


def disassembly(image: Path) -> dict:
    """Address -> (function, mnemonic, operands, size in bytes) for every instruction of the image."""
    insns, fn = {}, None
    prev = None
    for line in subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", str(image)], check=True,
                               stdout=subprocess.PIPE, text=True).stdout.splitlines():
        m = re.match(r"^([0-9a-f]{8}) <([^>]+)>:$", line)
        if m:
            fn = m.group(2)
            continue
        m = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m and fn is not None:
            addr = int(m.group(1), 16)
            if prev is not None:
                insns[prev][3] = addr - prev
            insns[addr] = [fn, m.group(2), m.group(3), 2]
            prev = addr
    return insns


def instr_cycles(mn: str, ops: str, taken: bool, pessimistic: bool) -> int:
    """Cortex-M4 cycles of one executed instruction (TRM instruction timings, see the module doc)."""
    p = 3 if pessimistic else 2
    base = mn.split(".")[0]
    if base in ("umlal", "smlal", "mla", "mls", "udiv", "sdiv", "tbb", "tbh"):
        root = base
    else:  # strip a condition suffix (bne -> b, movne -> mov); harmless for the 1-cycle ALU ops
        root = re.sub(r"(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)$", "", base) if len(base) > 2 else base
    if root in ("tbb", "tbh"):
        return 2 + p
    writes_pc = "pc" in ops.split(",")[0] or ("pc" in ops and root in ("pop", "ldm", "ldmia"))
    if root in ("push", "pop") or root.startswith(("ldm", "stm")):
        n = len(re.search(r"\{([^}]*)\}", ops).group(1).split(","))
        return 1 + n + (p if writes_pc else 0)
    if root in ("udiv", "sdiv"):
        return 12 if pessimistic else 7
    if root in ("mla", "mls", "smlal", "umlal"):
        return 2
    if root.startswith("ldrd") or root.startswith("strd"):
        return 3
    if root.startswith("ldr"):
        return 2 + (p if writes_pc else 0)
    if root.startswith("str"):
        return 2 if pessimistic else 1
    if root in ("b", "bl", "bx", "blx", "cbz", "cbnz") or base in ("b",) or writes_pc:
        return 1 + p if (taken or root in ("bl", "bx", "blx")) else 1
    return 1


def price(pcs: list, insns: dict, pessimistic: bool) -> dict:
    """Cycles of one traced call and its instructions per function."""
    cyc, per_fn = 0, {}
    for i, pc in enumerate(pcs):
        fn, mn, ops, size = insns[pc]
        taken = i + 1 < len(pcs) and pcs[i + 1] != pc + size
        cyc += instr_cycles(mn, ops, taken, pessimistic)
        per_fn[fn] = per_fn.get(fn, 0) + 1
    if pessimistic:
        cyc += FLASH_WS * len({pc // 16 for pc in pcs})
    return {"cycles": cyc, "per_function": dict(sorted(per_fn.items(), key=lambda kv: -kv[1]))}


def at_mcu(instr: int, cpi: float) -> dict:
    c = instr * cpi
    return {"cpi": round(cpi, 3), "cycles": round(c), "us": round(c / MCU_HZ * 1e6, 3),
            "period_share_pct": round(100.0 * c / (MCU_HZ * PERIOD_S), 3)}


def parse_args(argv):
    """The benchmark's options."""
    ap = Parser(prog="tools/bench target",
                description="Instructions per fuzzy step and per tick on the emulated Cortex-M4.")
    ap.add_argument("--shift", type=int, default=8, help="qemu -icount shift (>= 7 resolves 1 instruction)")
    ap.add_argument("--grid", type=int, default=121)
    ap.add_argument("--random", type=int, default=20000)
    ap.add_argument("--no-build", action="store_true")
    ap.add_argument("--cross-dir", type=Path, default=TOP / "build/cortex-m4",
                    help="cortex-m4 build tree holding bin/seat_emu_bench.elf (another one implies --no-build)")
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--gdb-calls", type=int, default=5, metavar="K",
                    help="fuzzy calls single-stepped for the cross-check (plus the worst one, ticks "
                         f"{TRACED_TICKS}, frame {TRACED_FRAME}); 0 skips the gdb phase and the cycle model")
    a = ap.parse_args(argv)
    if a.shift < 7:
        sys.exit("bench target: --shift must be >= 7 (one instruction must span more than 2 SysTick counts)")
    why = files.refusal(TARGET_JSON)
    if why:                             # before the build and the measurement: nothing written
        sys.exit(ap.fail(f"{TARGET_JSON.relative_to(TOP)} {why}"))
    return a


def measure(a, image: Path, gen: Path) -> dict:
    """Run the bench image under icount (and the gdb single-step traces): the per-call instruction counts
    ``fz`` (e, ec, n), ``frames`` (tick, n), ``ticks`` (tick, mode, frames sent, n), ``drv`` (driver call ->
    worst n), the calibration and the traces."""
    from seat_toolkit.firmware.vectors import fuzzy_vectors   # numpy: not for --help

    with tempfile.TemporaryDirectory(prefix="bench-target-") as tmp:
        work = Path(tmp)
        v = fuzzy_vectors(a.grid, a.random).astype("<i2")
        (work / "vectors.bin").write_bytes(v.tobytes())
        subprocess.run([str(gen), str(work / "script.bin")], check=True)
        status, console = run_qemu(image, ["vectors.bin", "script.bin", "out.txt"], work, a.timeout,
                                   ("-icount", f"shift={a.shift},align=off,sleep=off"))
        if status == EXIT_TIMEOUT:
            sys.exit(f"bench target: {image.name} hung (killed after {a.timeout} s)")
        if status != 0:
            sys.exit(f"bench target: {image.name} ended with status {status}\n{console}")
        lines = [ln.split() for ln in (work / "out.txt").read_text().splitlines()]
        overhead, checks = calibrate(lines, a.shift)

        def n_of(w: str) -> int:
            return round(to_instructions(int(w), a.shift)) - overhead

        fz = [(int(w[1]), int(w[2]), n_of(w[3])) for w in lines if w[0] == "fuzzy"]
        i_worst = max(range(len(fz)), key=lambda i: fz[i][2])
        traces, sel = [], []
        if a.gdb_calls > 0:
            k = min(a.gdb_calls, len(v) - 1)
            sel = list(range(k)) + [i_worst]
            want = {"fuzzy_c_semi_q4": list(range(1, k + 2)), "seat_ecu_tick": list(TRACED_TICKS),
                    "seat_ecu_on_frame": [TRACED_FRAME]}
            traces = gdb_trace(image, work, a.shift, v[sel].tobytes(), want)
    drv = {}
    for w in lines:
        if w[0] == "driver":
            drv.setdefault(w[1], []).append(n_of(w[2]))
    return {"overhead": overhead, "checks": checks, "fz": fz, "fz_n": [n for _, _, n in fz], "i_worst": i_worst,
            "frames": [(int(w[1]), n_of(w[2])) for w in lines if w[0] == "frame"],
            "ticks": [(int(w[1]), int(w[2]), int(w[3]), n_of(w[4])) for w in lines if w[0] == "tick"],
            "drv": {k: max(x) for k, x in drv.items()}, "traces": traces, "sel": sel}


def period_figures(m: dict) -> dict:
    """The icount figures per tick mode and per 1 ms period (frames handed over before tick t + 1, plus the
    tick), with and without the MCU port's CAN driver (measured against RAM register stand-ins): per period
    one RX interrupt and one can_poll_rx per received frame (+1 empty poll, priced as a full one), one
    can_send per frame sent; plus 12 + 10 cycles of exception entry/exit for the tick and each RX interrupt."""
    ticks, drv = m["ticks"], m["drv"]
    per_mode = {MODES.get(md, str(md)): summary([n for _, mm, _, n in ticks if mm == md])
                for md in sorted({t[1] for t in ticks})}
    frame_by_tick, nframes_by_tick = {}, {}
    for t, n in m["frames"]:
        frame_by_tick[t + 1] = frame_by_tick.get(t + 1, 0) + n
        nframes_by_tick[t + 1] = nframes_by_tick.get(t + 1, 0) + 1
    period = [n + frame_by_tick.get(t, 0) for t, _, _, n in ticks]
    if drv:
        period_drv = [n + frame_by_tick.get(t, 0) + nframes_by_tick.get(t, 0) * drv["rx_isr"]
                      + (nframes_by_tick.get(t, 0) + 1) * drv["poll_rx"] + sent * drv["send"]
                      for t, _, sent, n in ticks]
        exc_cycles = max(22 * (1 + nframes_by_tick.get(t, 0)) for t, *_ in ticks)
    else:
        period_drv, exc_cycles = period, 0
    return {"per_mode": per_mode, "status_ticks": summary([n for _, _, s, n in ticks if s > 1]),
            "period": period, "tick_all": summary([n for *_, n in ticks]), "period_drv": period_drv,
            "exc_cycles": exc_cycles}


def cycle_figures(m: dict, image: Path) -> tuple:
    """The gdb cross-check of the icount figures (exits on any disagreement) and the cycle model of the traced
    calls: (crosscheck, cycle_model, CPI typical, CPI pessimistic); (None, None, 1.5, 2.0) without traces."""
    traces, sel = m["traces"], m["sel"]
    if not traces:
        return None, None, 1.5, 2.0
    icount_of = {("fuzzy_c_semi_q4", i + 1): m["fz_n"][s] for i, s in enumerate(sel)}
    icount_of.update({("seat_ecu_tick", t): n for t, _, _, n in m["ticks"]})
    icount_of[("seat_ecu_on_frame", TRACED_FRAME)] = m["frames"][TRACED_FRAME - 1][1]
    pairs = [(c["fn"], c["hit"], icount_of[(c["fn"], c["hit"])], len(c["pcs"])) for c in traces]
    bad = [p for p in pairs if p[2] != p[3]]
    if bad or len(pairs) != len(sel) + len(TRACED_TICKS) + 1:
        sys.exit(f"bench target: icount and gdb single-step disagree (fn, call, icount, stepi): {bad or pairs}")
    crosscheck = {"method": "gdb-multiarch stepi through qemu's gdbstub until the return address",
                  "calls": len(pairs), "mismatches": 0,
                  "pairs": [{"fn": f, "call": h, "icount": x, "stepi": g} for f, h, x, g in pairs]}
    insns = disassembly(image)
    cycle_model = {}
    for c in traces:
        if c["fn"] == "fuzzy_c_semi_q4" and c["hit"] != len(sel):
            continue  # price only the worst fuzzy call
        name = {"fuzzy_c_semi_q4": "fuzzy_worst", "seat_ecu_on_frame": f"on_frame_{c['hit']}"}.get(
            c["fn"], f"tick_{c['hit']}")
        typ, pes = price(c["pcs"], insns, False), price(c["pcs"], insns, True)
        n = len(c["pcs"])
        cycle_model[name] = {"instructions": n, "cycles_typical": typ["cycles"],
                             "cycles_pessimistic": pes["cycles"], "cpi_typical": round(typ["cycles"] / n, 3),
                             "cpi_pessimistic": round(pes["cycles"] / n, 3),
                             "instructions_per_function": typ["per_function"]}
    cpi_t = max((x["cpi_typical"] for x in cycle_model.values()), default=1.5)
    cpi_p = max((x["cpi_pessimistic"] for x in cycle_model.values()), default=2.0)
    return crosscheck, cycle_model, cpi_t, cpi_p


def result_of(a, image: Path, m: dict, p: dict, cyc: tuple) -> dict:
    """The benchmark's JSON document (out/bench/target.json)."""
    crosscheck, cycle_model, cpi_t, cpi_p = cyc
    fz, fz_n, i_worst, tick_all = m["fz"], m["fz_n"], m["i_worst"], p["tick_all"]
    return {
        "method": (f"qemu-system-arm -M mps2-an386 -icount shift={a.shift}: 1 instruction = 2^{a.shift} ns "
                   "virtual time; SysTick (40 ns/count) read around one call; overhead from a 1-instruction "
                   "stub; verified on known-length callees and by gdb single-stepping, every run"),
        "image": str(image),
        "qemu_icount_shift": a.shift,
        "calibration": m["checks"],
        "harness_overhead_instructions": m["overhead"],
        "gdb_crosscheck": crosscheck,
        "fuzzy_step_instructions": {**summary(fz_n), "worst_input": {"e_um": fz[i_worst][0],
                                                                     "ec_10umps": fz[i_worst][1]},
                                    "goal_max": GOAL_FUZZY, "meets_goal": max(fz_n) <= GOAL_FUZZY},
        "on_frame_instructions": summary([n for _, n in m["frames"]]),
        "tick_instructions": {**tick_all, "per_mode": p["per_mode"], "status_ticks": p["status_ticks"],
                              "goal_max": GOAL_TICK, "meets_goal": tick_all["max"] <= GOAL_TICK},
        "period_instructions": {**summary(p["period"]), "what": "on_frame() of the frames of that ms + tick()"},
        "driver_instructions": m["drv"],
        "period_with_driver_instructions": {**summary(p["period_drv"]), "what": "period + CAN RX ISR, poll and "
                                            "send of the STM32F405 driver (exception entry/exit not included)"},
        "exception_entry_exit_cycles_worst_period": p["exc_cycles"],
        "cycle_model": cycle_model,
        "mcu": {"name": "STM32F405", "clock_hz": MCU_HZ, "period_s": PERIOD_S, "flash_wait_states": FLASH_WS},
        "at_mcu": {k: {"typical": at_mcu(n, cpi_t), "pessimistic": at_mcu(n, cpi_p)} for k, n in
                   (("fuzzy_worst", max(fz_n)), ("tick_worst", tick_all["max"]), ("period_worst", max(p["period"])),
                    ("period_with_driver_worst", max(p["period_drv"])))},
    }


def print_report(result: dict, m: dict, p: dict, cyc: tuple) -> None:
    """The benchmark's table on stdout."""
    crosscheck, cycle_model, cpi_t, cpi_p = cyc
    fz, i_worst, drv = m["fz"], m["i_worst"], m["drv"]
    print(f"target bench: {result['method']}")
    print(f"calibration: {len(m['checks'])} known-length calls exact (harness overhead {m['overhead']} instructions)")
    if crosscheck:
        print(f"gdb single-step cross-check: {crosscheck['calls']} calls, identical counts")
    print(f"{'instructions per call':34s} {'n':>6s} {'min':>6s} {'mean':>8s} {'max':>6s} {'goal':>6s}")
    rows = [("fuzzy_c_semi_q4 step", result["fuzzy_step_instructions"], GOAL_FUZZY),
            ("seat_ecu_on_frame (sensor frame)", result["on_frame_instructions"], None),
            ("seat_ecu_tick (all)", p["tick_all"], GOAL_TICK)]
    rows += [(f"  tick in {k}", s, None) for k, s in p["per_mode"].items()]
    rows += [("  tick sending status frames", p["status_ticks"], None),
             ("1 ms period (frames + tick)", result["period_instructions"], None),
             ("  + STM32 CAN driver", result["period_with_driver_instructions"], None)]
    for name, s, goal in rows:
        print(f"{name:34s} {s['n']:6d} {s['min']:6d} {s['mean']:8.1f} {s['max']:6d} {goal if goal else '':>6}")
    if drv:
        print("STM32 bxCAN driver per call: " + ", ".join(f"{k} {v}" for k, v in drv.items()))
    print(f"worst fuzzy input: e = {fz[i_worst][0]} um, ec = {fz[i_worst][1]} x 10 um/s")
    if cycle_model:
        print("cycle model of traced calls (instructions: cycles typical / pessimistic):")
        for k, c in cycle_model.items():
            top = ", ".join(f"{f} {n}" for f, n in list(c["instructions_per_function"].items())[:4])
            print(f"  {k:14s} {c['instructions']:5d}: {c['cycles_typical']:5d} / {c['cycles_pessimistic']:5d}"
                  f"  (top: {top})")
    print(f"at 168 MHz with CPI {cpi_t} typical / {cpi_p} pessimistic:")
    for k, d in result["at_mcu"].items():
        print(f"  {k:24s} {d['typical']['cycles']:6d} / {d['pessimistic']['cycles']:6d} cycles = "
              f"{d['typical']['period_share_pct']} / {d['pessimistic']['period_share_pct']} % of 1 ms")
    print(f"  (+ {p['exc_cycles']} cycles of exception entry/exit in the worst period)")


def main(argv=None) -> int:
    """``tools/bench target``: build, measure, write out/bench/target.json, print the table."""
    a = parse_args(argv)
    image, gen = build(a.no_build or a.cross_dir.resolve() != (TOP / "build/cortex-m4").resolve(), a.cross_dir)
    m = measure(a, image, gen)
    p = period_figures(m)
    cyc = cycle_figures(m, image)
    result = result_of(a, image, m, p, cyc)
    out = TARGET_JSON
    out.parent.mkdir(parents=True, exist_ok=True)
    files.write_atomic(out, json.dumps(result, indent=2) + "\n", mode=None)
    print_report(result, m, p, cyc)
    print(f"wrote {out.relative_to(TOP)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
