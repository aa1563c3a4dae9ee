#!/usr/bin/env python3
"""Software-in-the-loop run: the plant (roller_plant) and the ECU (seat_ecu_sil) as two processes on a bus.

    tools/sil --bus {lcm,vcan} --seat SEAT [--duration S] [--seed N] [--inject SPEC] [--realtime]
              [--reference] [--build DIR] [--timeout S] --out DIR

--bus lcm   LCM UDP multicast on loopback, a distinct port per run (parallel runs cannot cross-talk); the
            bus is recorded into DIR/bus.lcmlog by seat_sil_lcm_rec (lcm-logger's job with LCM's eventlog
            writer, without LCM's default 30-message subscription queue that made lcm-logger drop messages
            whenever it lagged; lcm-logger is the fallback when it is not built).
--bus vcan  SocketCAN on a virtual CAN interface; candump -L records it into DIR/bus.candump.log. Uses the
            host kernel's vcan when it has one, otherwise boots the Debian kernel in a QEMU guest
            (tools/vcan_vm) and runs the very same binaries from the host tree there; DIR comes back.
--reference also runs the plant's in-process `--controller firmware` run with the same arguments in the
            same environment (same guest for vcan: REFERENCE.md §7, libm may differ between host and guest) into
            DIR/reference.csv and compares seat_acc_mps2 bit for bit (the CSV prints 17 significant digits);
            the result names the first differing step and, when the two binaries carry different firmware
            (fingerprints exchanged in HELLO, firmware/port/host/sil_fw_id.h), says so (e.g. a seat_ecu_sil
            not rebuilt after a change of the fuzzy core).

Writes DIR/plant.csv (+ the plant's side files), DIR/ecu_trace.csv, DIR/ecu_stats.json, DIR/plant_bus.json,
the bus log, DIR/result.json and DIR/result.txt (the one-line result, also printed). The result line gives
faults= (frames the injector dropped/corrupted/duplicated/reordered/delayed/silenced, both directions),
failsafe=yes(T ticks, N entries)|no (from the ECU's trace), misses, late answers, retransmissions (lockstep SYNC re-sent after 250 ms without an answer), stale
duplicates, reorder waits, fw=same|DIFFERENT, log_missing_* (frames each end sent that the bus log lacks:
a run with an incomplete log FAILS) and, in realtime, the timer statistics.
Bad arguments (an --inject spec is checked by seat_ecu_sil --check-inject, the parser the run uses) are
refused before anything starts or is created: one line naming the option, exit 2. Interrupted (Ctrl-C),
it removes the run's partial data files (bus log, ECU trace and statistics, plant CSV) and names them and
the logs it kept in one line. --bus vcan prints progress on stderr: the VM boot, then the simulated
seconds done (read from the ECU's trace as it grows).
Lockstep never depends on timing (firmware/port/host/sil_bus.h, "Lockstep integrity"): a frame the OS
delays is waited for, a lost answer is retransmitted, a lost sample fails the run loudly (seat_ecu_sil exit 5).
Scheduling (as root): plant and ECU run SCHED_FIFO 20; in lockstep both are pinned to one CPU (each
hand-over a local context switch) and the LCM recorder runs on the OTHER CPU(s), never preempting them:
SCHED_FIFO 1 (SCHED_OTHER load cannot starve it); candump / lcm-logger share the pair's CPU at SCHED_FIFO 30 (so
they lose nothing). --recorder lcm-logger records with lcm-logger; --recorder-sched WHERE-PRIO places the recorder.
As root it also keeps LCM multicast on lo and raises net.core.rmem_max to 64 MiB (the recorder's socket
buffer). --no-rt, --no-pin turn the scheduling off; lockstep results do not depend on it, only the speed.
Speed: `tools/bench sil` (figures: RESULTS.md section 4, "SIL").
Realtime (--realtime): the ECU's own 1 kHz absolute-deadline timer. The same run first measures the
machine's own timer (seat_timer_baseline: the ECU's tick loop without its work, same policy, priority and
duration) and --max-overrun-frac F judges the ECU's wake-up log against it (seat_toolkit.sil.timer): no catch-up
burst, no busy-wait, no uncounted periods, skipped periods <= 2 x baseline + F, no drift beyond the
baseline's phase. Where the bare loop itself cannot hold 1 ms the machine-relative checks are not judged:
the result says so with the machine's figures and tools/sil exits 77 (skipped), never a silent pass.
Starts every child in its own process group, kills only those, on any exit path (Ctrl-C included); children
also get SIGTERM if this process dies (PR_SET_PDEATHSIG). Exit status: 0 ok, 1 a child failed or the
reference differs (with --require-identical), 2 bad arguments, 77 realtime checks not judgeable on this
machine (see above), 130 interrupted.
"""
import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time

from seat_toolkit import files
from seat_toolkit.cli_parser import Parser
from seat_toolkit.constants import SEMI_ACTIVE
from seat_toolkit.sil import timer as sil_timer
from seat_toolkit.sil.procs import (LCM_GROUP, Stopped, _on_signal, find_build, free_lcm_port,
                                            lcm_loopback_multicast, stop_all, stopped_here)
from seat_toolkit.sil.result import a_w_of, one_line, remove_partial
from seat_toolkit.sil.run import RECORDER_SCHED, floor_args, run_inner, run_vcan

def check_inject(a, build):
    """One line why the --inject spec is invalid ("" = valid), by the parser of the run (seat_ecu_sil)."""
    p = subprocess.run([os.path.join(build, "bin", "seat_ecu_sil"), "--check-inject", a.inject],
                       capture_output=True, text=True)
    if p.returncode != 0:
        return (p.stderr.strip().splitlines() or [f"--inject '{a.inject}': rejected (rc {p.returncode})"])[0]
    # times after the end of the run would silently inject nothing
    for key, val in re.findall(r"(?:^|,)(from|silence)=([0-9.eE+-]+)", a.inject):
        if float(val) >= a.duration:
            return f"--inject: {key}={val} s is not before the end of the run (--duration {a.duration:g} s)"
    return ""


def check_plant_args(a, build):
    """One line why roller_plant would refuse this run's arguments ("" = fine): `roller_plant --check` with the
    plant arguments of the run (no bus is opened, nothing written)."""
    plant = os.path.join(build, "bin", "roller_plant")
    if not os.path.exists(plant):
        return ""  # a probe-only build: the run reports it
    cmd = [plant, "--check", "--seat", a.seat, "--controller", "lcm", "--duration", repr(a.duration),
           "--seed", str(a.seed), "--out", os.path.join(os.path.abspath(a.out), "plant.csv")]
    for kv in a.set or []:
        cmd += ["--set", kv]
    cmd += floor_args(a)
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return (p.stderr.strip().splitlines() or [f"roller_plant --check: exit {p.returncode}"])[0]
    return ""


def parser():
    """The ``tools/sil`` argument parser (the hidden ``--inner``, ``--ecu-arg``, ``--ecu-bin`` are for the vcan
    guest and the tests)."""
    ap = Parser(prog="sil", description=__doc__.split("\n")[0],
                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--bus", required=True, help="lcm | lcm:URL | vcan | socketcan:IFACE")
    ap.add_argument("--seat", required=True, choices=SEMI_ACTIVE,
                    help="a semi-active seat (sas, sas_qzss): passive seats have no controller to put on the bus")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds (default 10)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--inject", default=None, help="drop=P,corrupt=P,dup=P,reorder=P,silence=T0:DUR,delay=MS,"
                                                   "from=T0,until=T1,dir=up|down|both,seed=N (firmware/port/host/sil_fault.h)")
    ap.add_argument("--realtime", action="store_true", help="pace both ends to the wall clock (default lockstep)")
    ap.add_argument("--reference", action="store_true", help="also run --controller firmware and compare")
    ap.add_argument("--require-identical", action="store_true", help="fail unless bit-identical to the reference")
    ap.add_argument("--no-pin", action="store_true", help="lockstep: do not pin plant, ECU and recorder to one CPU")
    ap.add_argument("--no-rt", action="store_true", help="do not run plant and ECU at SCHED_FIFO (root only)")
    ap.add_argument("--no-record", action="store_true", help="no bus recorder (benchmark of the bare transport)")
    ap.add_argument("--recorder", choices=("auto", "lcm-logger"), default="auto",
                    help="LCM bus recorder: auto = seat_sil_lcm_rec when built, else lcm-logger (default auto)")
    ap.add_argument("--recorder-sched", default="auto", metavar="WHERE-PRIO",
                    help="the recorder's CPU and policy (as root): WHERE same|other|any (the pair's CPU, the other "
                         "CPUs, any), PRIO fifoN (SCHED_FIFO N, 1..99)|other (SCHED_OTHER nice -20); default auto: "
                         "seat_sil_lcm_rec other-fifo1, lcm-logger and candump same-fifo30")
    ap.add_argument("--max-overrun-frac", type=float, default=None,
                    help="realtime: judge the ECU's timer against the machine's own baseline measured in the same "
                         "run: fail on a catch-up burst, a busy-wait, uncounted periods, drift beyond the baseline, or "
                         "skipped periods above 2 x the baseline's fraction + F (seat_toolkit.sil.timer); exit 77 when "
                         "the machine itself cannot hold 1 ms")
    ap.add_argument("--profile", choices=("paper", "calibrated"), default="paper",
                    help="plant parameter profile, passed to roller_plant --profile (default paper; "
                         "calibrated = plant_sim/config/calibrated_roller.toml, plant_sim/MODEL.md section K)")
    ap.add_argument("--set", action="append", help="passed to roller_plant --set")
    ap.add_argument("--floor", metavar="SOURCE",
                    help="the seat bench instead of the roller: passed to roller_plant --floor (iso7096:EM1..EM9, "
                         "sine:F_HZ:AMP_MPS2 or a CSV/.npy floor file; plant_sim/MODEL.md section B)")
    ap.add_argument("--plant", choices=("roller", "probe"), default="roller",
                    help="roller = roller_plant (default); probe = seat_sil_probe, a synthetic sensor that checks every "
                         "bus command against an in-process ECU (transport tests and benchmark)")
    ap.add_argument("--build", help="build directory with bin/roller_plant and bin/seat_ecu_sil (default build/dev)")
    ap.add_argument("--timeout", type=float, default=600.0, help="kill the plant after this many wall s")
    ap.add_argument("--ecu-timeout", type=float, default=10.0, help="ECU's plant-gone timeout, s")
    ap.add_argument("--vm-timeout", type=float, default=600.0, help="wall-clock limit of the whole VM run, s")
    ap.add_argument("--out", required=True)
    ap.add_argument("--inner", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--ecu-arg", action="append", help=argparse.SUPPRESS)  # tests: extra seat_ecu_sil argument
    ap.add_argument("--ecu-bin", default="seat_ecu_sil", help=argparse.SUPPRESS)  # tests: seat_ecu_sil_test
    return ap


def check_args(ap, a):
    """Refuse bad arguments before anything starts or is created: one line naming the option, exit 2
    (``ap.error``). ``--inject`` and the plant arguments are checked by the parsers of the run's own binaries."""
    if not (0 < a.duration <= 1e5):
        ap.error(f"--duration {a.duration}: must be in (0, 1e5] s")
    if a.bus not in ("lcm", "vcan") and not a.bus.startswith(("lcm:", "socketcan:")):
        ap.error(f"--bus {a.bus}: not one of lcm, vcan, lcm:URL, socketcan:IFACE")
    for name in ("timeout", "ecu_timeout", "vm_timeout"):
        if not (0 < getattr(a, name) <= 1e6):
            ap.error(f"--{name.replace('_', '-')} {getattr(a, name)}: must be in (0, 1e6] s")
    if a.seed < 0:
        ap.error(f"--seed {a.seed}: must be >= 0")
    if a.recorder_sched != "auto" and not RECORDER_SCHED.fullmatch(a.recorder_sched):
        ap.error(f"--recorder-sched {a.recorder_sched}: not auto or WHERE-PRIO (WHERE same|other|any, "
                 "PRIO fifo1..fifo99|other)")
    if not a.out or (os.path.exists(a.out) and not os.path.isdir(a.out)):
        ap.error(f"--out '{a.out}': must name a folder (it holds the run's files)")
    why = files.refusal(os.path.join(a.out, "result.json"))
    if why:
        ap.error(f"--out {a.out}: result.json {why}")
    if a.inject is not None:
        why = check_inject(a, find_build(a.build))
        if why:
            ap.error(why)
    for kv in a.set or []:
        if "=" not in kv or kv.startswith("="):
            ap.error(f"--set '{kv}': expected section.key=value")
    if a.plant == "roller":
        why = check_plant_args(a, find_build(a.build))
        if why:
            ap.error(why)


def dispatch(a, out):
    """Run on the bus ``a.bus`` names: the vcan guest for ``vcan``, else this machine. Returns the result dict."""
    if a.bus == "vcan":
        return run_vcan(a, out)
    if a.bus == "lcm":
        note = lcm_loopback_multicast()
        port = free_lcm_port(a.seed)
        # A 64 MiB receive buffer per socket: the recorder must not drop datagrams when it lags.
        spec = f"lcm:udpm://{LCM_GROUP}:{port}?ttl=0&recv_buf_size=67108864"
        path = f"host (LCM udpm port {port}; {note})"
    elif a.bus.startswith("socketcan:"):
        spec = a.bus
        path = f"{os.environ.get('SEAT_VCAN_PATH', 'host')} iface {a.bus[10:]}"
    else:
        spec, path = a.bus, "host"
    return run_inner(a, spec, path)


def dispatch_stoppable(a, out):
    """:func:`dispatch`, where a stop (:func:`seat_toolkit.sil.procs.stop_registered`) that killed one of the
    run's children, or refused to start one, is :class:`seat_toolkit.sil.procs.Stopped` (whatever the run made of
    its killed children: an exit status, an early recorder exit, a missing file), raised after the children are
    stopped and the run's partial data files removed. Returns the result dict."""
    try:
        res = dispatch(a, out)
        if not stopped_here():
            return res
        why = Stopped("the SIL run's children were killed by a stop")
    except Stopped as e:
        why = e
    except Exception as e:
        if not stopped_here():
            raise
        why = Stopped(f"the SIL run's children were killed by a stop ({type(e).__name__} after it)")
    stop_all()
    remove_partial(out)
    raise why


def finish(a, out, res, t0, quiet=False):
    """Complete the result (a_w of the plant log and of the reference, the verdict), write DIR/result.json and
    DIR/result.txt, print the one-line result (unless `quiet`). Returns the exit status: 0 ok, 1 failed,
    77 realtime unjudged."""
    res["require_identical"] = a.require_identical
    res["max_overrun_frac"] = a.max_overrun_frac
    if res.get("plant_rc") == 0 and os.path.exists(os.path.join(out, "plant.csv")):
        res["a_w_mps2"] = a_w_of(os.path.join(out, "plant.csv"))
        if res.get("reference") and os.path.exists(os.path.join(out, "reference.csv")):
            res["reference"]["a_w_mps2"] = a_w_of(os.path.join(out, "reference.csv"))
    res["wall_total_s"] = round(time.monotonic() - t0, 3)
    ok, line = one_line(res)
    res["ok"] = ok
    skipped = ok and (res.get("realtime_verdict") or {}).get("status") == "skip"
    res["line"] = line
    files.write_atomic(os.path.join(out, "result.json"), json.dumps(res, indent=1), mode=None)
    with open(os.path.join(out, "result.txt"), "w") as f:
        f.write(line + "\n")
    if not quiet:
        print(line)
    return sil_timer.EXIT_UNJUDGED if skipped else 0 if ok else 1


STALE = ("result.txt", "result.json", "plant_bus.json", "ecu_stats.json", "plant.csv.meta.json",
         "inner_result.json", "reference.csv", "reference.csv.meta.json", "ecu_trace.csv")


def run(argv=None, quiet=False) -> int:
    """One SIL run of the command line `argv` (the options of ``tools/sil``) in this process, from any thread.

    The children the run starts are its thread's own and stopped when it returns (runs in parallel threads
    do not touch each other's). Bad arguments: one line on stderr, nothing created, exit status 2.

    Parameters
    ----------
    argv : list of str, optional
        The options (default ``sys.argv[1:]``).
    quiet : bool
        Write the one-line result into DIR/result.txt only, do not print it.

    Returns
    -------
    int
        The exit status of ``tools/sil`` (0 ok, 1 failed, 2 bad arguments, 77 realtime unjudged, 130 interrupted).

    Raises
    ------
    seat_toolkit.sil.procs.Stopped
        A stop (:func:`seat_toolkit.sil.procs.stop_registered`, a sweep's) killed the run's children or refused
        to start one: nothing of the run runs on, its partial data files are removed, no result is written.
    """
    ap = parser()
    try:
        a = ap.parse_args(argv)
        check_args(ap, a)
    except SystemExit as e:   # --help (0) or one line on stderr (2)
        return e.code if isinstance(e.code, int) else 2
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    for stale in STALE:
        if os.path.exists(os.path.join(out, stale)):
            os.remove(os.path.join(out, stale))
    t0 = time.monotonic()
    try:
        res = dispatch_stoppable(a, out)
    except KeyboardInterrupt:
        stop_all()
        removed, kept = remove_partial(out)
        print("sil: interrupted; stopped every child it started; "
              + (f"removed the partial {', '.join(removed)}" if removed else "no data file written")
              + (f"; logs kept in {out}: {', '.join(kept)}" if kept else ""), file=sys.stderr)
        return 130
    except SystemExit as e:   # no build tree (procs.find_build): its one line
        if isinstance(e.code, str):
            print(e.code, file=sys.stderr)
        return e.code if isinstance(e.code, int) else 1
    finally:
        stop_all()
    if a.inner:  # inside the VM: the outer run finishes the summary on the host
        with open(os.path.join(out, "inner_result.json"), "w") as f:
            json.dump(res, f)
        return 0
    return finish(a, out, res, t0, quiet)


def main(argv=None):
    """``tools/sil``: SIGTERM interrupts the run like Ctrl-C (its children stopped, partial data removed); then
    :func:`run`. Returns the exit status."""
    signal.signal(signal.SIGTERM, _on_signal)
    return run(argv)


if __name__ == "__main__":
    sys.exit(main())
