#!/usr/bin/env bash
# By hand (not a ctest): lockstep bit-identity under artificial load. Starts LOAD busy-loop processes
# (default 4), then RUNS lockstep runs of
# DURATION s of sas_qzss per bus with --reference --require-identical, and prints each result line.
#   tests/sil/stress_determinism.sh [--build DIR] [--bus lcm|vcan|both] [--runs N] [--duration S] [--load N]
# Exit 1 if any run was not bit-identical. The busy loops are this script's children and are killed on exit.
set -euo pipefail
top="$(cd "$(dirname "$0")/../.." && pwd)"
build="$top/build/dev"; bus=both; runs=3; dur=60; load=4
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;; --bus) bus="$2"; shift 2 ;; --runs) runs="$2"; shift 2 ;;
    --duration) dur="$2"; shift 2 ;; --load) load="$2"; shift 2 ;;
    *) echo "stress_determinism: unknown option $1" >&2; exit 2 ;;
  esac
done
out="$(mktemp -d /tmp/sil_stress.XXXXXX)"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
for _ in $(seq "$load"); do ( while :; do :; done ) & pids+=($!); done
sleep 2
echo "load: $load busy loops; $(uptime)"
fail=0
buses=$([ "$bus" = both ] && echo "lcm vcan" || echo "$bus")
for b in $buses; do
  for i in $(seq "$runs"); do
    line=$("$top/tools/sil" --bus "$b" --seat sas_qzss --duration "$dur" --seed "$i" \
           --reference --require-identical --build "$build" --out "$out/$b$i" | tail -n1) || fail=1
    echo "$(date -u +%T) load1=$(cut -d' ' -f1 /proc/loadavg) $line"
  done
done
echo "outputs in $out"
exit "$fail"
