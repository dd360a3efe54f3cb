#!/usr/bin/env bash
# run_user_phases.sh: the user's real run, phase by phase. Runs `drumbeat-sim SCENE --duration T`
# in interleaved rounds without and with --out (a run file in a scratch directory) and prints each
# round's phase lines (settling, spin-up, rotation: rate and open contacts per particle, from the
# summary of drumbeat-sim) and the median rate of each phase and mode. This is the figure to read
# beside tools/bench/run_sim_bench.sh, whose bed turns at full speed from its first step.
#
# usage: tools/bench/run_user_phases.sh [--build DIR] [--rounds K] [--threads T]
#                                       [--duration S] [--scene FILE] [-- extra drumbeat-sim options]
#   defaults: build, 3 rounds, 1 thread, 0.7 s (the 0.5 s spin-up and 0.2 s of rotation),
#   scenes/paper-F10-n40.json
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$root/build"
rounds=3
threads=1
duration=0.7
scene="$root/scenes/paper-F10-n40.json"
extra=()
while [[ $# -gt 0 ]]; do
    case "$1" in
    --build) build="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --scene) scene="$2"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "run_user_phases.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
sim="$build/bin/drumbeat-sim"
[[ -x $sim ]] || { echo "run_user_phases.sh: $sim not built (tools/test builds it)" >&2; exit 2; }
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "command: $sim $scene --duration $duration --threads $threads [--out RUN.h5] ${extra[*]}"
for k in $(seq 1 "$rounds"); do
    for mode in none out; do
        out_opt=()
        [[ $mode == out ]] && out_opt=(--out "$scratch/run.h5")
        OMP_NUM_THREADS="$threads" "$sim" "$scene" --duration "$duration" --threads "$threads" \
            "${out_opt[@]}" "${extra[@]}" 2>/dev/null >"$scratch/summary.txt"
        # "phases     settling  0.283 s in 20.1 s wall: 2.1 M particle-steps/s, ..." and the
        # continuation lines: phase name, then the rate before "M particle-steps/s".
        sed -n '/^phases/,/^events/p' "$scratch/summary.txt" | grep -v '^events' |
            sed 's/^phases *//; s/^ *//' | while read -r line; do
            echo "round $k $mode $line"
        done
        rm -f "$scratch/run.h5"
    done
done | tee "$scratch/rounds.txt"
echo "medians (M particle-steps/s) by phase and mode:"
python3 - "$scratch/rounds.txt" <<'PY'
import statistics, sys
rates = {}
for line in open(sys.argv[1]):
    w = line.split()
    rate = float(w[w.index("particle-steps/s,") - 2])
    rates.setdefault((w[3], w[2]), []).append(rate)
for (phase, mode), v in sorted(rates.items()):
    print(f"  {phase:<9} {mode:<4} {statistics.median(v):.3g} ({len(v)} rounds: {min(v):.3g}-{max(v):.3g})")
PY
