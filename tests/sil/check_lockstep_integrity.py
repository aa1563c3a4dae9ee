#!/usr/bin/env python3
"""Lockstep integrity over LCM: nothing an OS (or a stale binary) does may make a run silently differ.

Each case runs tools/sil (2 s of sas_qzss, --reference --require-identical) with seat_ecu_sil_test (the
test build of seat_ecu_sil) and the one of its test hooks (tests/sil/sil_ecu_hooks_test.c) that emulates
the fault, and checks the outcome against what the protocol promises
(firmware/port/host/sil_bus.h, "Lockstep integrity"):

  fw_mismatch  the ECU runs other firmware (a different differentiator cut-off, as a stale binary would):
               the run fails and the result names the firmware mismatch and the first differing step.
  lost_cmd     the ECU's CMD of tick 700 never reaches the plant: retransmitted, still bit-identical.
  late_frame   a sensor frame arrives only after the SYNC that announces it: the ECU waits, bit-identical.
  lost_frame   a sensor frame never arrives: the ECU fails loudly (exit 5) instead of ticking without it.
"""
import argparse
import json
import os
import subprocess
import sys

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

CASES = {
    "fw_mismatch": ["--test-ec-cutoff-dhz", "150"],
    "lost_cmd": ["--test-lose-tx-step", "700"],
    "late_frame": ["--test-delay-rx-frame", "300"],
    "lost_frame": ["--test-lose-rx-frame", "500"],
}


def run(build, out, ecu_args):
    cmd = [os.path.join(TOP, "tools", "sil"), "--bus", "lcm", "--seat", "sas_qzss",
           "--duration", "2", "--seed", "3", "--reference", "--require-identical", "--build", build, "--out", out,
           "--ecu-bin=seat_ecu_sil_test"]
    for x in ecu_args:
        cmd.append(f"--ecu-arg={x}")
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    with open(os.path.join(out, "result.json")) as f:
        return p.returncode, json.load(f), p.stdout + p.stderr


def check(name, rc, res):
    ref = res.get("reference") or {}
    pb = res.get("plant_bus") or {}
    ecu = res.get("ecu_stats") or {}
    line = res.get("line", "")
    if name == "fw_mismatch":
        assert rc == 1, "a firmware mismatch must fail --require-identical"
        assert pb.get("fw_match") is False, f"fw_match should be false: {pb.get('ecu_fw_id')} {pb.get('plant_fw_id')}"
        assert ref.get("identical") is False and ref.get("first_diff_row") is not None
        assert "different_firmware_build" in line and "first_diff_step=" in line, line
    elif name == "lost_cmd":
        assert rc == 0 and ref.get("identical") is True, line
        assert pb.get("retransmits", 0) >= 1 and pb.get("misses") == 0, pb
        assert ecu.get("lockstep", {}).get("resent", 0) >= 1, ecu.get("lockstep")
    elif name == "late_frame":
        assert rc == 0 and ref.get("identical") is True, line
        assert ecu.get("lockstep", {}).get("reorder_waits", 0) >= 1, ecu.get("lockstep")
    elif name == "lost_frame":
        assert rc == 1 and res.get("ecu_rc") == 5, line
        assert "lost_by_the_OS" in line, line


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--case", choices=sorted(CASES), action="append")
    a = ap.parse_args()
    failed = 0
    for name in a.case or list(CASES):
        rc, res, text = run(a.build, os.path.join(a.out, name), CASES[name])
        try:
            check(name, rc, res)
            print(f"ok   {name}: {res.get('line', '')[:220]}")
        except AssertionError as e:
            failed += 1
            print(f"FAIL {name}: {e}\n{text}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
