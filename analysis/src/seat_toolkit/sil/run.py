"""One SIL run: recorder, ECU and plant (or the transport probe) on a bus on this machine (:func:`run_inner`),
or the same inside the vcan guest of ``tools/vcan_vm`` (:func:`run_vcan`)."""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

from seat_toolkit.experiment import paths
from seat_toolkit.sil.procs import find_build, poll, start, stop, wait
from seat_toolkit.sil.result import bus_log_facts, failsafe_of, fault_counts, read_column, realtime_stats


#: ``--recorder-sched`` values: WHERE-PRIO, WHERE = same (the pair's CPU) | other (the other CPUs) | any,
#: PRIO = fifoN (SCHED_FIFO N, 1..99) | other (SCHED_OTHER nice -20); "auto" picks per recorder (see placement)
RECORDER_SCHED = re.compile(r"(same|other|any)-(fifo([1-9][0-9]?)|other)")


def recorder_mode(a, use_own: bool, other: list) -> str:
    """The recorder's WHERE-PRIO: ``--recorder-sched`` when given, else other-fifo1 for seat_sil_lcm_rec
    when there are other CPUs (SCHED_OTHER load cannot starve it there, and it never preempts the pair), else
    same-fifo30 (lcm-logger, candump: on the pair's CPU, preempting the sender for every frame)."""
    if a.recorder_sched != "auto":
        return a.recorder_sched
    return "other-fifo1" if use_own and other else "same-fifo30"


def placement(a, bus_spec, build):
    """Where plant, ECU and recorder run: ``(pin, rec_prefix, use_own, own_rec, logs)``.

    ``pin`` is the taskset prefix of plant and ECU ([] unpinned), ``rec_prefix`` the taskset/chrt/nice prefix
    of the recorder, ``use_own`` whether ``own_rec`` (seat_sil_lcm_rec) records (else lcm-logger / candump),
    ``logs`` the ``recorder_sched`` and ``cpu_pin`` facts of the result.
    """
    logs = {}
    # Lockstep is a ping-pong: with both ends on ONE CPU every hand-over is a local context
    # switch instead of a cross-CPU wake-up of an idle vCPU (a several times shorter round trip).
    # --no-pin turns it off. Where the recorder runs decides the speed (tools/bench sil measures both):
    #  * LCM with our recorder (seat_sil_lcm_rec: no per-subscription queue limit, records every message as
    #    long as the 64 MiB socket buffer holds; it drains in 1 ms batches, so senders pay no wake-up per
    #    datagram): on the OTHER CPU(s) at SCHED_FIFO 1, never preempting the pair, and SCHED_OTHER load
    #    cannot starve it. An incomplete log fails the run (log_missing_*);
    #  * lcm-logger (LCM's default queue of 30 messages drops whenever it lags 0.3 ms) and candump: on the
    #    pair's CPU at SCHED_FIFO 30, preempting the sender for every frame.
    # Realtime: not pinned; the recorder at SCHED_FIFO 30 (it blocks between frames: starves nobody).
    # --recorder-sched WHERE-PRIO overrides the placement of the recorder.
    root = os.geteuid() == 0 and shutil.which("chrt") is not None
    pin = []
    if not a.no_pin and not a.realtime and shutil.which("taskset"):
        pin = ["taskset", "-c", str(max(os.sched_getaffinity(0)))]
    own_rec = os.path.join(build, "bin", "seat_sil_lcm_rec")
    use_own = bus_spec.startswith("lcm:") and os.path.exists(own_rec) and a.recorder != "lcm-logger"
    other = [c for c in sorted(os.sched_getaffinity(0)) if pin and str(c) != pin[-1]]
    where, prio = recorder_mode(a, use_own, other).split("-", 1)
    rpin = (["taskset", "-c", ",".join(map(str, other))] if where == "other" and other else
            pin if where == "same" else [])
    if not root:
        rsched = []
    elif prio.startswith("fifo"):
        rsched = ["chrt", "-f", prio[4:]]
    else:
        rsched = ["nice", "-n", "-20"]
    nice = rpin + rsched
    logs["recorder_sched"] = "-" if a.no_record else f"{'cpu ' + rpin[-1] if rpin else 'any cpu'}, " + (
        f"SCHED_FIFO {prio[4:]}" if rsched[:1] == ["chrt"] else "SCHED_OTHER nice -20" if rsched else "SCHED_OTHER")
    logs["cpu_pin"] = pin[-1] if pin else "none"
    return pin, nice, use_own, own_rec, logs


def floor_args(a) -> list:
    """``["--floor", SOURCE]`` for roller_plant when ``--floor`` was given (a file by its absolute name, so that
    the plant finds it from any folder, also in the vcan guest), else ``[]``."""
    if not getattr(a, "floor", None):
        return []
    src = a.floor
    if not src.startswith(("iso7096:", "sine:")):
        src = os.path.abspath(src)
    return ["--floor", src]


def reference_run(a, out, plant_bin, plant_rc):
    """The plant's in-process ``--controller firmware`` run with the run's arguments into DIR/reference.csv, and
    its bit-for-bit comparison of seat_acc_mps2 with DIR/plant.csv: {"rc", "rows", "rows_ref", "identical",
    "first_diff_row"} (the comparison only when both runs succeeded)."""
    ref_cmd = [plant_bin, "--seat", a.seat, "--controller", "firmware", "--profile", a.profile,
               "--duration", str(a.duration), "--seed", str(a.seed), "--out", os.path.join(out, "reference.csv")]
    for kv in a.set or []:
        ref_cmd += ["--set", kv]
    ref_cmd += floor_args(a)
    rp = start(ref_cmd, stdout=subprocess.DEVNULL, stderr=open(os.path.join(out, "reference.log"), "w"))
    ref_rc = wait(rp, timeout=a.timeout)
    ref = {"rc": ref_rc}
    if ref_rc == 0 and plant_rc == 0:
        x = read_column(os.path.join(out, "plant.csv"), "seat_acc_mps2")
        y = read_column(os.path.join(out, "reference.csv"), "seat_acc_mps2")
        first = next((i for i, (u, v) in enumerate(zip(x, y)) if u != v), None)
        ref.update(rows=len(x), rows_ref=len(y), identical=(len(x) == len(y) and first is None),
                   first_diff_row=first)
    return ref


def start_recorder(a, bus_spec, out, nice, use_own, own_rec, logs):
    """Start the bus recorder (none with --no-record) and wait until it listens: ``(process or None, the bus
    log's path, the path it records into)``; the recorder's name goes to ``logs``."""
    logs["recorder"] = "none"
    if a.no_record:
        return None, None, None
    if bus_spec.startswith("lcm:"):
        log_path = rec_path = os.path.join(out, "bus.lcmlog")
        if use_own:
            rec_cmd = [own_rec, "--lcm-url", bus_spec[4:], "--out", log_path]
            logs["recorder"] = "seat_sil_lcm_rec"
        else:
            logger = shutil.which("lcm-logger", path=str(paths.ROOT / ".venv" / "bin")) or shutil.which("lcm-logger")
            rec_cmd = [logger, "-q", "-f", f"--lcm-url={bus_spec[4:]}", log_path]
            logs["recorder"] = "lcm-logger"
        rec = start(nice + rec_cmd,
                    stdout=subprocess.DEVNULL, stderr=open(os.path.join(out, "recorder.log"), "w"))
    else:
        log_path = os.path.join(out, "bus.candump.log")
        # In the guest the output folder is 9p: candump writes to the guest's tmpfs first (a blocked 9p
        # write would overflow its socket buffer) and the log is moved into DIR afterwards.
        rec_path = log_path
        if os.environ.get("SEAT_VCAN_PATH") == "vm":
            rec_path = os.path.join("/tmp", f"sil_candump_{os.getpid()}.log")
        logs["recorder"] = "candump"
        rec = start(nice + ["candump", "-L", "-r", "4194304", bus_spec.split(":", 1)[1]], stdout=open(rec_path, "w"),
                    stderr=open(os.path.join(out, "recorder.log"), "w"))
    logs["bus_log"] = os.path.basename(log_path)
    # The recorder must listen before the first frame: wait until it has bound (file created / grace).
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and poll(rec) is None:
        if os.path.exists(log_path) or bus_spec.startswith("socketcan:"):
            break
        time.sleep(0.02)
    time.sleep(0.3 if bus_spec.startswith("lcm:") else 0.05)
    if poll(rec) is not None:
        raise RuntimeError(f"recorder exited early (rc {rec.returncode}); see {out}/recorder.log")
    return rec, log_path, rec_path


def start_ecu(a, bus_spec, out, build, rt, logs):
    """Start the ECU (in realtime after the machine's own timer baseline, measured now); the process."""
    rt_args = []
    if a.realtime:
        # The machine's own 1 ms capability, measured now, exactly as the ECU is about to run (policy, priority,
        # CPU set, duration): the bare tick loop without the ECU's work (sil.timer judges against it).
        base_cmd = rt + [os.path.join(build, "bin", "seat_timer_baseline"), "--duration", str(a.duration),
                         "--wake-log", os.path.join(out, "baseline_wake.csv"),
                         "--stats", os.path.join(out, "baseline_stats.json")]
        bp = start(base_cmd, stdout=subprocess.DEVNULL, stderr=open(os.path.join(out, "baseline.log"), "w"))
        logs["baseline_rc"] = wait(bp, timeout=a.duration + 30.0)
        rt_args = ["--wake-log", os.path.join(out, "ecu_wake.csv")]
    mode = "--realtime" if a.realtime else "--lockstep"
    return start(rt + [os.path.join(build, "bin", a.ecu_bin), "--bus", bus_spec, mode,
                       "--timeout-ms", str(int(a.ecu_timeout * 1000)),
                       "--trace", os.path.join(out, "ecu_trace.csv"), "--stats", os.path.join(out, "ecu_stats.json")]
                 + rt_args + (a.ecu_arg or []),
                 stdout=subprocess.DEVNULL, stderr=open(os.path.join(out, "ecu.log"), "w"))


def plant_command(a, bus_spec, out, build):
    """The plant's command: roller_plant with the bus as its controller, or the transport probe."""
    if a.plant == "probe":  # the transport probe instead of the plant (tests/bench of bus + ECU port)
        cmd = [os.path.join(build, "bin", "seat_sil_probe"), "--bus", bus_spec,
               "--steps", str(int(round(a.duration * 1000))), "--seed", str(a.seed),
               "--stats", os.path.join(out, "plant_bus.json")]
    else:
        cmd = [os.path.join(build, "bin", "roller_plant"), "--seat", a.seat, "--controller", bus_spec,
               "--profile", a.profile, "--duration", str(a.duration), "--seed", str(a.seed),
               "--out", os.path.join(out, "plant.csv")]
    if a.realtime:
        cmd.append("--realtime")
    if a.inject:
        cmd += ["--inject", a.inject]
    if a.plant != "probe":
        for kv in a.set or []:
            cmd += ["--set", kv]
        cmd += floor_args(a)
    return cmd


def child_errors(out, rcs) -> dict:
    """``{who_error: the last line of its log}`` of each child of ``rcs`` ({who: exit status}) that failed."""
    errs = {}
    for who, rc_ in rcs.items():
        log = os.path.join(out, f"{who}.log")
        if rc_ != 0 and os.path.exists(log):
            with open(log, errors="replace") as f:
                lines = [ln.strip() for ln in f if ln.strip() and "exit (" not in ln]
            if lines:
                errs[f"{who}_error"] = lines[-1][:300]
    return errs


def read_side_files(a, out, res) -> None:
    """Into ``res``: the plant's bus statistics (its meta data's controller_meta, written to plant_bus.json)
    and the ECU's statistics."""
    meta = os.path.join(out, "plant.csv.meta.json")
    if a.plant != "probe" and os.path.exists(meta):  # the plant's bus statistics are its controller_meta
        try:
            with open(meta) as f:
                cm = json.load(f).get("controller_meta", {})
            with open(os.path.join(out, "plant_bus.json"), "w") as f:
                json.dump(cm, f, indent=1)
        except ValueError:
            pass
    for name in ("ecu_stats.json", "plant_bus.json"):
        pth = os.path.join(out, name)
        if os.path.exists(pth):
            try:
                with open(pth) as f:
                    res[name.split(".")[0]] = json.load(f)
            except ValueError:
                res[name.split(".")[0]] = "unreadable"


def run_inner(a, bus_spec, env_note):
    """Run plant + ECU (+ recorder) here, on `bus_spec` ('lcm:URL' or 'socketcan:IFACE')."""
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    build = find_build(a.build)
    t_start = time.monotonic()
    # 1. recorder (placement: see placement()).
    pin, nice, use_own, own_rec, logs = placement(a, bus_spec, build)
    rec, log_path, rec_path = start_recorder(a, bus_spec, out, nice, use_own, own_rec, logs)
    # 2. ECU, then plant (the plant's HELLO handshake waits for the ECU)
    # As root both ends run SCHED_FIFO: in realtime they sleep between 1 ms ticks, in lockstep they block
    # on every round trip, so neither can starve anybody (and the kernel's RT throttling bounds a bug);
    # without it a loaded CI machine shows multi-ms wake-up jitter and lockstep stalls. Lockstep results
    # do not depend on scheduling (deterministic), only its speed does. --no-rt turns it off.
    rt = ["chrt", "-f", "20"] if not a.no_rt and os.geteuid() == 0 and shutil.which("chrt") else []
    logs["rt_sched"] = "SCHED_FIFO 20" if rt else "SCHED_OTHER"
    rt = pin + rt
    ecu = start_ecu(a, bus_spec, out, build, rt, logs)
    t_plant = time.monotonic()
    plant = start(rt + plant_command(a, bus_spec, out, build), stdout=open(os.path.join(out, "plant.out"), "w"),
                  stderr=open(os.path.join(out, "plant.log"), "w"))
    try:
        plant_rc = wait(plant, timeout=a.timeout)
    except subprocess.TimeoutExpired:
        plant_rc = f"timeout({stop(plant)})"
    wall_plant = time.monotonic() - t_plant
    try:
        ecu_rc = wait(ecu, timeout=max(5.0, a.ecu_timeout + 2.0))
    except subprocess.TimeoutExpired:
        ecu_rc = f"timeout({stop(ecu)})"
    time.sleep(0.2)  # let the recorder flush the last frames
    if rec is not None:
        stop(rec, signal.SIGINT)
        if rec_path != log_path:
            shutil.move(rec_path, log_path)
    # 3. the in-process reference in the same environment
    ref = (reference_run(a, out, os.path.join(build, "bin", "roller_plant"), plant_rc)
           if a.reference and a.plant != "probe" else None)
    res = {"bus": bus_spec, "path": env_note, **child_errors(out, {"ecu": ecu_rc, "plant": plant_rc}),
           "plant": a.plant, "seat": a.seat, "duration_s": a.duration, "seed": a.seed,
           "mode": "realtime" if a.realtime else "lockstep", "inject": a.inject or "",
           "plant_rc": plant_rc, "ecu_rc": ecu_rc, "wall_plant_s": round(wall_plant, 3),
           "rtf": round(a.duration / wall_plant, 2) if wall_plant > 0 else None,
           "wall_total_s": round(time.monotonic() - t_start, 3), **logs}
    read_side_files(a, out, res)
    if ref is not None:
        res["reference"] = ref
    if a.realtime:
        res["realtime"] = realtime_stats(out, res.get("ecu_stats"))
    bus_log_facts(a, res, log_path)
    if isinstance(res.get("plant_bus"), dict):
        res["faults_injected"] = fault_counts(res["plant_bus"])
    res["failsafe"] = failsafe_of(os.path.join(out, "ecu_trace.csv"))
    return res


def last_trace_step(path):
    """The step of the last complete row of the ECU's trace (it grows by one row per simulated ms, flushed in
    64 KiB blocks, about 2 simulated s), or None."""
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            size = f.tell()
            f.seek(max(0, size - 4096))
            tail = f.read().split(b"\n")
    except OSError:
        return None
    for row in reversed(tail[:-1]):  # the last piece is an incomplete row (or empty)
        head = row.split(b",", 1)[0]
        if head.isdigit():
            return int(head)
    return None


def vcan_progress(p, trace, duration_s):
    """Wait for tools/vcan_vm, forwarding its progress lines (VM boot) and printing the simulated seconds
    done (the ECU trace's last step) on stderr: updated in place on a terminal, else every 10 %.
    Returns its (stdout, stderr)."""
    import threading
    chunks = {"out": [], "err": []}

    def pump(stream, key, forward):
        for line in stream:
            chunks[key].append(line)
            if forward and line.startswith(("vcan_vm: booting", "vcan_vm: guest up")):
                sys.stderr.write(("\r\033[K" if tty else "") + line)
                sys.stderr.flush()

    tty = sys.stderr.isatty()
    threads = [threading.Thread(target=pump, args=(p.stdout, "out", False), daemon=True),
               threading.Thread(target=pump, args=(p.stderr, "err", True), daemon=True)]
    for t in threads:
        t.start()
    t0, shown = time.monotonic(), -1
    steps = int(round(duration_s * 1000))
    while poll(p) is None:
        time.sleep(0.5)
        k = last_trace_step(trace + ".tmp")  # seat_ecu_sil writes it under .tmp, renamed at the end
        if k is None:
            continue
        pct = min(100, int(100 * (k + 1) / max(steps, 1)))
        if tty:
            sys.stderr.write(f"\rsil: vcan: simulated {(k + 1) / 1000:.1f} of {duration_s:g} s ({pct} %), "
                             f"wall {time.monotonic() - t0:.0f} s")
        elif pct // 10 > shown:
            shown = pct // 10
            sys.stderr.write(f"sil: vcan: simulated {(k + 1) / 1000:.1f} of {duration_s:g} s ({pct} %), "
                             f"wall {time.monotonic() - t0:.0f} s\n")
        sys.stderr.flush()
    if tty:
        sys.stderr.write("\r\033[K")
    for t in threads:
        t.join(timeout=5)
    return "".join(chunks["out"]), "".join(chunks["err"])


def run_vcan(a, out):
    """--bus vcan: tools/vcan_vm runs this runner (``--inner``) where a vcan interface exists."""
    inner = [sys.executable, "-m", "seat_toolkit.sil.cli", "--inner", "--bus", "socketcan:${IFACE}", "--seat", a.seat,
             "--duration", str(a.duration), "--seed", str(a.seed), "--out", out, "--timeout", str(a.timeout),
             "--ecu-timeout", str(a.ecu_timeout), "--plant", a.plant, "--profile", a.profile] \
        + (["--no-record"] if a.no_record else []) + ["--recorder", a.recorder, "--recorder-sched", a.recorder_sched] \
        + (["--no-rt"] if a.no_rt else []) + (["--no-pin"] if a.no_pin else [])
    if a.build:
        inner += ["--build", os.path.abspath(a.build) if not os.path.isabs(a.build) else a.build]
    else:
        inner += ["--build", find_build(None)]
    if a.inject:
        inner += ["--inject", a.inject]
    if a.realtime:
        inner.append("--realtime")
    if a.reference:
        inner.append("--reference")
    for kv in a.set or []:
        inner += ["--set", kv]
    inner += floor_args(a)
    # The interface name is only known where the command runs: a tiny sh wrapper substitutes it.
    script = " ".join("'" + x.replace("'", "'\\''") + "'" if "${IFACE}" not in x else '"' + x.replace("${IFACE}", "${SEAT_VCAN_IFACE}") + '"'
                      for x in inner)
    cmd = [str(paths.ROOT / "tools" / "vcan_vm"), "--share", out, "--timeout", str(int(a.vm_timeout)), "--",
           "sh", "-c", script]
    p = start(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    so, se = vcan_progress(p, os.path.join(out, "ecu_trace.csv"), a.duration)
    with open(os.path.join(out, "vcan_vm.log"), "w") as f:
        f.write(so + se)
    note = next((ln for ln in se.splitlines() if ln.startswith("vcan_vm: path=")), "vcan_vm: path=?")
    note = note[len("vcan_vm: path="):]
    pth = os.path.join(out, "inner_result.json")
    if p.returncode != 0 or not os.path.exists(pth):
        sys.stderr.write(se)
        return {"bus": "socketcan", "path": note, "seat": a.seat, "duration_s": a.duration,
                "seed": a.seed, "mode": "realtime" if a.realtime else "lockstep", "inject": a.inject or "",
                "plant_rc": f"vm rc {p.returncode}", "ecu_rc": "?", "wall_plant_s": 0.0, "rtf": None}
    with open(pth) as f:
        res = json.load(f)
    os.remove(pth)
    res["path"] = note
    return res
