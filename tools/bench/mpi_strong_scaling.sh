#!/usr/bin/env bash
# mpi_strong_scaling.sh: strong scaling of drumbeat-sim from 1 to 2 ranks on a settled paper bed
# against LIGGGHTS on 1 and 2 ranks, in interleaved rounds of one sitting (docs/PERFORMANCE.md,
# "Strong scaling on paper-F20-n40"). Not a test.
#
# usage: tools/bench/mpi_strong_scaling.sh SCENE SETTLED.h5 BED.data [WORKDIR]
#   SETTLED.h5  a drumbeat-sim run of SCENE whose last checkpoint is the settled, turning bed
#               (drumbeat-sim SCENE --duration 0.6 --set drum.spin_up=0 --out SETTLED.h5)
#   BED.data    the peers' bed of the same scene (sim_bench SCENE --settle 0.5 --write-data BED.data)
# env: ROUNDS (3), DURATION (0.02 s of drumbeat-sim from the bed), BUILD (build), and
#      run_peers.sh's STEPS, SETTLE, DT for LIGGGHTS (PEERS=liggghts)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
scene="${1:?usage: mpi_strong_scaling.sh SCENE SETTLED.h5 BED.data [WORKDIR]}"
settled="${2:?settled run file}"
bed="${3:?the peers bed (data file)}"
work="${4:-$(mktemp -d)}"
mkdir -p "$work"
sim="$root/${BUILD:-build}/bin/drumbeat-sim"
ROUNDS="${ROUNDS:-3}"
DURATION="${DURATION:-0.02}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none
rate() { # the summary's rotation rate, M particle-steps/s
    awk '/^wall time/ {for (i = 1; i <= NF; i++) if ($i ~ /particle-steps\/s/) {v = $(i - 1); sub(",", "", v); printf "%.3g\n", v / 1e6}}' "$1"
}
echo "machine: nproc $(getconf _NPROCESSORS_ONLN),$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg)"
printf 'round\tprogram\tconfig\tM particle-steps/s\n'
for r in $(seq 1 "$ROUNDS"); do
    for cfg in "1x1" "1x2" "2x1"; do
        ranks=${cfg%x*} threads=${cfg#*x}
        log="$work/drumbeat.$cfg.r$r.log"
        launch=()
        [[ $ranks -gt 1 ]] && launch=(mpirun --oversubscribe -n "$ranks")
        OMP_NUM_THREADS=$threads OMP_WAIT_POLICY=passive "${launch[@]}" "$sim" "$scene" \
            --from "$settled" --duration "$DURATION" --threads "$threads" \
            --set output.checkpoint_interval=0 --out "$work/b.$cfg.h5" >"$log" 2>&1
        printf '%s\tdrumbeat\t%s ranks x %s threads\t%s\n' "$r" "$ranks" "$threads" "$(rate "$log")"
    done
    REPEATS=1 PEERS=liggghts "$here/peers/run_peers.sh" "$bed" "$work/peers.r$r" |
        awk -v r="$r" '/^liggghts +np=[0-9]+ repeat/ {split($2, a, "=");
            for (i = 1; i < NF; i++) if ($i == "=") v = $(i + 1);
            printf "%s\tliggghts\t%s ranks\t%s\n", r, a[2], v}'
done
echo "load at the end $(cut -d' ' -f1-3 /proc/loadavg)"
