#!/usr/bin/env bash
# run_sim_bench.sh: builds sim_bench (Release) and runs the engine benchmark of docs/PERFORMANCE.md,
# then (unless --no-peers) the peers LIGGGHTS and LAMMPS from the same settled bed.
#
# usage: tools/bench/run_sim_bench.sh [--build DIR] [--wait-quiet SECONDS] [--no-peers]
#                                     [--runs K] [-- extra sim_bench options]
#   --build DIR        build directory (default build-bench; configured with -DCMAKE_BUILD_TYPE=Release)
#   --wait-quiet S     first wait, polling every 60 s for up to S seconds, until the 1-minute load
#                      average is below LOAD_MAX (default 1.5); measures anyway after S seconds
#   --runs K           sim_bench processes to run (each prints R repeats per sink; default 1)
# env: THREADS (1) and SORT_EVERY (0): the benchmark's one-core bed without re-sorting (sim_bench
#      itself defaults to the library's, as drumbeat-sim: every core, re-sort every 20 rebuilds),
#      STEPS (2000), REPEATS (3), SETTLE (0.1 s), WARMUP (500), BED (a data file from an earlier
#      sim_bench --write-data: start from it instead of filling and settling), and run_peers.sh's
#      PEER_STEPS (3000) and PEER_SETTLE (1000): run_peers.sh's STEPS and SETTLE (in steps), plus its
#      other variables (REPEATS is shared).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$root/build-bench"
wait_quiet=0
peers=1
runs=1
extra=()
while [[ $# -gt 0 ]]; do
    case "$1" in
    --build) build="$2"; shift 2 ;;
    --wait-quiet) wait_quiet="$2"; shift 2 ;;
    --no-peers) peers=0; shift ;;
    --runs) runs="$2"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "run_sim_bench.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
LOAD_MAX="${LOAD_MAX:-1.5}"

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target sim_bench >/dev/null

load1() { cut -d' ' -f1 /proc/loadavg; }
waited=0
while [[ $waited -lt $wait_quiet ]] && awk -v l="$(load1)" -v m="$LOAD_MAX" 'BEGIN{exit !(l >= m)}'; do
    echo "waiting for a quiet machine: load $(cut -d' ' -f1-3 /proc/loadavg) (${waited} s so far)"
    sleep 60
    waited=$((waited + 60))
done
echo "measuring at load $(cut -d' ' -f1-3 /proc/loadavg)"

# The peer decks (peers/in.*) and the issue's peer figures are at G = 1e8 Pa: the benchmark stays
# there (BENCH_G to change it), although the paper scenes now run at 3e8 (docs/STUDY.md). The
# drum turns at full speed from the first step, as in the peer decks (the scenes' 0.5 s spin-up
# would leave the whole timed window in a nearly resting bed).
out="$build/bench"
mkdir -p "$out"
for k in $(seq 1 "$runs"); do
    data_opt=()
    [[ $k == 1 ]] && data_opt=(--write-data "$out/bed.data")
    [[ -n ${BED:-} ]] && data_opt+=(--read-data "$BED")
    "$build/bin/sim_bench" --threads "${THREADS:-1}" --sort-every "${SORT_EVERY:-0}" \
        --steps "${STEPS:-2000}" --repeats "${REPEATS:-3}" \
        --settle "${SETTLE:-$([[ -n ${BED:-} ]] && echo 0 || echo 0.1)}" --warmup "${WARMUP:-500}" "${data_opt[@]}" \
        --set "stiffness.shear_modulus=${BENCH_G:-1e8}" --set drum.spin_up=0 "${extra[@]}" |
        tee "$out/sim_bench.$k.txt"
done
if [[ $peers == 1 ]]; then
    STEPS="${PEER_STEPS:-3000}" SETTLE="${PEER_SETTLE:-1000}" "$root/tools/bench/peers/run_peers.sh" "$out/bed.data" "$out/peers" |
        tee "$out/peers.txt"
fi
