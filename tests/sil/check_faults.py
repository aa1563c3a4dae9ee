#!/usr/bin/env python3
"""Fault-injection checks of the SIL (issue "SIL" §5), run by ctest.

For one fault spec: runs tools/sil (lockstep, LCM) with the fault active in a window, then checks from the
ECU's own per-tick trace (ecu_trace.csv, written by seat_ecu_sil) and the plant-side bus statistics:

1. the ECU's counters (or, for a pure constant delay that E2E cannot see, the plant's late-answer count)
   register the fault, and only once it is active (all zero before the window);
2. FAILSAFE engages no later than one tick after the configured detection threshold: at every tick whose
   sample age (ticks since the last accepted sample) exceeds N = SENSOR_TIMEOUT_TICKS the mode is FAILSAFE,
   and the first FAILSAFE of a silence comes exactly at last-valid-tick + N + 1 (STATE_MACHINE.md);
3. the ECU recovers after the fault ends: NORMAL again within N + K + slack ticks of the window end and at
   the end of the run;
4. nothing crashes: both processes exit 0;
5. the run's a_w is printed next to a fault-free run's (when the plant and the analysis package are used).

The expected tick numbers are derived here from the trace's own accepted-sample column and the documented
thresholds — not from the ECU's mode column, which is what is being checked.

    check_faults.py --fault NAME --build DIR --out DIR [--plant roller|probe]
"""
import argparse
import csv
import json
import os
import subprocess
import sys

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
N_TIMEOUT = 10   # SEAT_ECU_DEFAULT_SENSOR_TIMEOUT_TICKS (firmware/app/seat_ecu.h)
K_RECOVER = 50   # SEAT_ECU_DEFAULT_RECOVERY_SAMPLES
FAILSAFE, NORMAL = 2, 1
T_FROM, T_UNTIL, T_END = 2.0, 3.0, 4.5  # fault window and run length, s

# Fault name -> (inject spec, which counters must rise, what it also needs)
FAULTS = {
    "drop": (f"drop=0.3,dir=both,from={T_FROM},until={T_UNTIL}", ["lost_frames"]),
    "corrupt": (f"corrupt=0.2,dir=both,from={T_FROM},until={T_UNTIL}", ["crc_errors"]),
    "dup": (f"dup=0.2,dir=both,from={T_FROM},until={T_UNTIL}", ["counter_errors"]),
    "reorder": (f"reorder=0.2,dir=both,from={T_FROM},until={T_UNTIL}", ["counter_errors"]),
    "silence": (f"silence={T_FROM}:{T_UNTIL - T_FROM}", ["sensor_timeouts"]),
    "delay": (f"delay=30,dir=up,from={T_FROM},until={T_UNTIL}", ["sensor_timeouts", "counter_errors"]),
    "none": ("", []),
}


def read_trace(path):
    with open(path) as f:
        return [{k: int(v) for k, v in row.items()} for row in csv.DictReader(f)]


def run_sil(a, spec, out):
    cmd = [os.path.join(TOP, "tools", "sil"), "--bus", "lcm", "--seat", "sas_qzss",
           "--duration", str(T_END), "--seed", "7", "--build", a.build, "--plant", a.plant, "--out", out]
    if spec:
        cmd += ["--inject", spec]
    p = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(p.stdout)
    if p.returncode != 0:
        sys.stderr.write(p.stderr)
    with open(os.path.join(out, "result.json")) as f:
        return p.returncode, json.load(f)


def check(a):
    spec, must_rise = FAULTS[a.fault]
    fails = []
    rc, res = run_sil(a, spec, os.path.join(a.out, a.fault))
    if rc != 0 or res.get("plant_rc") != 0 or res.get("ecu_rc") != 0:
        fails.append(f"a process failed: tools/sil rc {rc}, plant {res.get('plant_rc')}, ecu {res.get('ecu_rc')}")
    tr = read_trace(os.path.join(a.out, a.fault, "ecu_trace.csv"))
    steps = [r["step"] for r in tr]
    if steps != list(range(steps[0], steps[0] + len(steps))) or len(steps) < int(T_END * 1000) - 1:
        fails.append(f"the ECU did not tick once per step ({len(steps)} ticks for {T_END} s)")
    t_from, t_until = int(T_FROM * 1000), int(T_UNTIL * 1000)
    before = [r for r in tr if r["step"] < t_from]
    last = tr[-1]

    # 1. counters: zero before the window, risen after it.
    for c in ("crc_errors", "counter_errors", "lost_frames", "sensor_timeouts", "length_errors", "implausible_samples"):
        if before and before[-1][c] != 0:
            fails.append(f"{c} = {before[-1][c]} before the fault window")
    for c in must_rise:
        if last[c] == 0:
            fails.append(f"the ECU's {c} did not see the fault (still 0)")
    pb = res.get("plant_bus", {})
    if a.fault in ("corrupt",) and pb.get("cmd_rejected", 0) == 0:
        fails.append("the plant rejected no corrupted command (E2E on the ECU -> plant direction)")
    if a.fault == "delay" and pb.get("late_answers", 0) == 0:
        fails.append("the plant saw no late answers under a constant delay")
    if a.fault == "none" and any(last[c] for c in ("crc_errors", "counter_errors", "lost_frames", "sensor_timeouts")):
        fails.append(f"fault-free run has error counts: {last}")

    # 2. FAILSAFE timing, from the accepted-sample column only.
    last_ok_step, prev_ok = None, 0
    first_fs_in_window = None
    expected_first_fs = None
    for r in tr:
        if r["rx_sensor_ok"] > prev_ok:
            last_ok_step = r["step"]
        prev_ok = r["rx_sensor_ok"]
        if last_ok_step is None:
            continue
        age = r["step"] - last_ok_step
        if age > N_TIMEOUT and r["mode"] != FAILSAFE:
            fails.append(f"step {r['step']}: sample age {age} > N={N_TIMEOUT} but mode {r['mode']} (not FAILSAFE)")
            break
        if age == N_TIMEOUT + 1 and expected_first_fs is None and r["step"] >= t_from:
            expected_first_fs = r["step"]
        if r["mode"] == FAILSAFE and first_fs_in_window is None and r["step"] >= t_from:
            first_fs_in_window = r["step"]
    if a.fault == "silence":
        if first_fs_in_window is None:
            fails.append("no FAILSAFE during the sensor silence")
        elif first_fs_in_window > t_from - 1 + N_TIMEOUT + 1:
            fails.append(f"FAILSAFE at step {first_fs_in_window}, later than last valid sample "
                         f"(step {t_from - 1}) + N + 1 = {t_from + N_TIMEOUT}")
        elif expected_first_fs is not None and first_fs_in_window != expected_first_fs:
            fails.append(f"FAILSAFE at step {first_fs_in_window}, expected exactly {expected_first_fs}")

    # 3. recovery after the window.
    after = [r for r in tr if r["step"] >= t_until + N_TIMEOUT + K_RECOVER + 60]
    if a.fault != "none":
        if not after or after[0]["mode"] != NORMAL or last["mode"] != NORMAL:
            m = after[0]["mode"] if after else None
            fails.append(f"no recovery: mode {m} at step {after[0]['step'] if after else '?'}, final {last['mode']}")
    elif any(r["mode"] != NORMAL for r in tr if r["step"] > K_RECOVER + 5):
        fails.append("fault-free run left NORMAL")

    # 4. the result line says how many faults were injected and whether the ECU entered FAILSAFE: counted
    # here from the injectors' own counters and the trace's mode column.
    line = res.get("line", "")
    n_inj = sum(int(v) for d in ("fault_up", "fault_down") for k, v in (pb.get(d) or {}).items() if k != "passed")
    if spec and f" faults={n_inj}" not in line:
        fails.append(f"result line lacks faults={n_inj}: {line}")
    if a.fault not in ("none", "silence") and n_inj == 0:
        fails.append("the injectors report no fault in the window")
    fs_ticks = sum(1 for r in tr if r["mode"] == FAILSAFE)
    fs_entries = sum(1 for p_, r in zip([None] + tr[:-1], tr) if r["mode"] == FAILSAFE and (p_ is None or p_["mode"] != FAILSAFE))
    want = f" failsafe=yes({fs_ticks}_ticks,{fs_entries}_entries)" if fs_ticks else " failsafe=no"
    if want not in line:
        fails.append(f"result line lacks{want}: {line}")

    aw = res.get("a_w_mps2")
    print(f"check_faults: fault={a.fault} inject='{spec}' final: mode={last['mode']} crc={last['crc_errors']} "
          f"counter={last['counter_errors']} lost={last['lost_frames']} timeouts={last['sensor_timeouts']} "
          f"plant: misses={pb.get('misses')} late={pb.get('late_answers')} cmd_rejected={pb.get('cmd_rejected')} "
          f"first_failsafe={first_fs_in_window} a_w={aw}")
    if a.fault != "none":
        # The fault-free run is SIL.Fault.none's (ctest fixture); run it here only when it is missing.
        ref = os.path.join(a.out, "none", "result.json")
        if os.path.exists(ref):
            with open(ref) as f:
                res0 = json.load(f)
        else:
            res0 = run_sil(a, "", os.path.join(a.out, "none"))[1]
        print(f"check_faults: a_w with {a.fault}: {aw}  fault-free: {res0.get('a_w_mps2')} m/s^2")
    for f_ in fails:
        print("FAIL:", f_)
    return 1 if fails else 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fault", required=True, choices=sorted(FAULTS))
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--plant", choices=("roller", "probe"), default="roller")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    return check(a)


if __name__ == "__main__":
    sys.exit(main())
