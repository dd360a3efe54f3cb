#!/usr/bin/env bash
# peer_rounds.sh: the interleaved rounds behind the engine and peer tables of docs/PERFORMANCE.md.
# Each round runs, one after the other on the same settled bed:
#   sim_bench --sink none,null,memory on 1 thread, on 2 threads (fixed shares) and on 2 threads
#   with --balance time (1,500 timed steps each, after 300 warm-up steps, re-sorting every 20
#   rebuilds), then tools/bench/peers/run_peers.sh (LIGGGHTS and LAMMPS, 1 process and 2 MPI
#   ranks, 3,000 timed steps after 1,000), so every program meets the machine in the same state.
# It prints one line per round (M particle-steps/s) and the medians over the rounds.
#
# usage: tools/bench/peer_rounds.sh [--build DIR] [--rounds N] [--bed FILE] [--no-peers]
#   --build DIR   build folder with bin/sim_bench (default build-bench; built here if missing)
#   --rounds N    rounds (default 5)
#   --bed FILE    settled bed as a LAMMPS data file (default DIR/bed_settled.data; written first
#                 when missing, with the command of docs/PERFORMANCE.md "The benchmark bed")
#   --no-peers    drumbeat only
# env: STEPS (1500), WARMUP (300), PEER_STEPS (3000), PEER_SETTLE (1000), BENCH_G (1e8 Pa).
# Output folder: DIR/rounds (raw sim_bench outputs, the peers' logs, rounds.tsv).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$root/build-bench"
rounds=5
bed=""
peers=1
while [[ $# -gt 0 ]]; do
    case "$1" in
    --build) build="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --bed) bed="$2"; shift 2 ;;
    --no-peers) peers=0; shift ;;
    *) echo "peer_rounds.sh: unknown option '$1'; allowed: --build DIR, --rounds N, --bed FILE, --no-peers" >&2; exit 2 ;;
    esac
done
if ! [[ $rounds =~ ^[1-9][0-9]*$ ]]; then
    echo "peer_rounds.sh: --rounds: '$rounds' is not a whole number >= 1" >&2
    exit 2
fi
bench="$build/bin/sim_bench"
if [[ ! -x $bench ]]; then
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$build" -j2 --target sim_bench >/dev/null
fi
G="${BENCH_G:-1e8}"
bed="${bed:-$build/bed_settled.data}"
if [[ ! -f $bed ]]; then
    echo "writing the bed $bed (fill, settle up to 0.5 s, 2,000 steps of rotation)"
    "$bench" --set "stiffness.shear_modulus=$G" --set drum.spin_up=0 --settle 0.5 --warmup 2000 \
        --steps 100 --repeats 1 --sink none --threads 2 --write-data "$bed" >/dev/null
fi
out="$build/rounds"
mkdir -p "$out"
tsv="$out/rounds.tsv"
printf 'round\tprogram\tconfig\tmode\tMPS\n' >"$tsv"

# The median line of sim_bench's results table for each mode: "mode MPS/s-median ...".
engine() { # round label args...
    local r="$1" label="$2"
    shift 2
    local log="$out/r$r.$label.txt"
    "$bench" --read-data "$bed" --set "stiffness.shear_modulus=$G" --set drum.spin_up=0 --settle 0 \
        --warmup "${WARMUP:-300}" --steps "${STEPS:-1500}" --repeats 1 --sort-every 20 \
        --sink none,null,memory "$@" >"$log"
    awk -v r="$r" -v c="$label" '/^results/ {on = 1; next}
        on && ($1 == "none" || $1 == "null" || $1 == "memory") {printf "%s\tdrumbeat\t%s\t%s\t%s\n", r, c, $1, $2}' \
        "$log" >>"$tsv"
}

echo "machine: nproc $(getconf _NPROCESSORS_ONLN),$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$rounds"); do
    engine "$r" 1-thread --threads 1
    engine "$r" 2-threads --threads 2
    engine "$r" 2-threads-time --threads 2 --balance time
    if [[ $peers == 1 ]]; then
        STEPS="${PEER_STEPS:-3000}" SETTLE="${PEER_SETTLE:-1000}" REPEATS=1 \
            "$root/tools/bench/peers/run_peers.sh" "$bed" "$out/peers.r$r" >"$out/peers.r$r.txt"
        awk -F'\t' -v r="$r" '{printf "%s\t%s\t%s-rank\tnone\t%s\n", r, $1, $2, $6}' \
            "$out/peers.r$r/results.tsv" >>"$tsv"
    fi
    printf 'round %s: ' "$r"
    awk -F'\t' -v r="$r" '$1 == r {printf "%s %s %s %s; ", $2, $3, $4, $5}' "$tsv"
    echo
done

echo
echo "medians over $rounds rounds, M particle-steps/s (events on = null: built, encoded, batched, handed over; memory: also kept)"
awk -F'\t' 'NR > 1 {k = $2 " " $3 " " $4; v[k] = v[k] " " $5; if (!(k in seen)) {seen[k] = 1; order[++n] = k}}
    END {for (i = 1; i <= n; ++i) {m = split(substr(v[order[i]], 2), a, " ");
        for (x = 1; x <= m; ++x) for (y = x + 1; y <= m; ++y) if (a[y] + 0 < a[x] + 0) {t = a[x]; a[x] = a[y]; a[y] = t}
        med = (m % 2) ? a[(m + 1) / 2] : 0.5 * (a[m / 2] + a[m / 2 + 1]);
        printf "  %-34s %7.2f  (%d rounds, %.2f to %.2f)\n", order[i], med, m, a[1], a[m]}}' "$tsv"
echo "raw outputs and rounds.tsv in $out"
