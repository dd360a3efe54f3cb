#!/usr/bin/env bash
# run_peers.sh: runs LIGGGHTS 3.8 and LAMMPS (Debian packages `liggghts`, `lammps`) on the
# drumbeat scene paper-F10-n40 with 1 process and 2 MPI ranks, REPEATS times each, and prints a
# table of particle-steps/s from their "Loop time" lines (timed part only: the `run ${steps}` after
# an untimed `run ${settle}`). Both start from the same bed as sim_bench: a data file written by
#   build-bench/bin/sim_bench --write-data BED.data ...
# (tools/bench/run_sim_bench.sh does this). Not a test; see docs/PERFORMANCE.md.
#
# usage: tools/bench/peers/run_peers.sh BED.data [WORKDIR]
# env:   STEPS (3000) timed steps, SETTLE (1000) untimed steps first, REPEATS (3),
#        DT (12.84e-6 s, the scene's step), OMEGA (4.18879 rad/s = 40 rpm), RANKS ("1 2"),
#        PEERS ("liggghts lammps"), TIMEOUT (180 s per run), EG and EW (Pa: LIGGGHTS' glass and
#        acrylic Young's moduli, for a scene at another stiffness than G = 1e8 Pa)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
data="${1:?usage: run_peers.sh BED.data [WORKDIR]}"
data="$(cd "$(dirname "$data")" && pwd)/$(basename "$data")"
work="${2:-$(mktemp -d /tmp/drumbeat-peers.XXXXXX)}"
mkdir -p "$work"
STEPS="${STEPS:-3000}"
SETTLE="${SETTLE:-1000}"
REPEATS="${REPEATS:-3}"
DT="${DT:-12.84e-6}"
OMEGA="${OMEGA:-4.18879}"
RANKS="${RANKS:-1 2}"
PEERS="${PEERS:-liggghts lammps}"
TIMEOUT="${TIMEOUT:-180}"

# Open MPI refuses root unless told; vader's single-copy (CMA) needs ptrace, often denied in
# containers.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMP_NUM_THREADS=1

python3 "$here/make_drum_stl.py" "$work/drum.stl" >/dev/null
# LIGGGHTS needs the mesh's atom type (3) to exist.
sed 's/^2 atom types$/3 atom types/' "$data" >"$work/bed3.data"

binary_of() {
    case "$1" in
    liggghts) command -v liggghts || command -v lmp_liggghts || true ;;
    lammps) command -v lmp || command -v lmp_serial || command -v lmp_mpi || true ;;
    esac
}

echo "machine: nproc $(getconf _NPROCESSORS_ONLN), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2-), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "scene: $(grep -m1 -o '^[0-9]* atoms' "$data"), dt $DT s, omega $OMEGA rad/s, settle $SETTLE + timed $STEPS steps, $REPEATS repeats"
results="$work/results.tsv"
: >"$results"
for peer in $PEERS; do
    bin="$(binary_of "$peer")"
    if [[ -z "$bin" ]]; then
        echo "$peer: not installed (apt-get install -y $peer); skipped"
        continue
    fi
    for np in $RANKS; do
        for r in $(seq 1 "$REPEATS"); do
            log="$work/$peer.np$np.r$r.log"
            if [[ $peer == liggghts ]]; then
                args=(-in "$here/in.liggghts_drum" -var data "$work/bed3.data" -var stl "$work/drum.stl")
                # Young's moduli for another stiffness (LIGGGHTS only; default G = 1e8 Pa)
                [[ -n ${EG:-} ]] && args+=(-var Eg "$EG")
                [[ -n ${EW:-} ]] && args+=(-var Ew "$EW")
            else
                args=(-in "$here/in.lammps_drum" -var data "$data")
            fi
            args+=(-var dt "$DT" -var omega "$OMEGA" -var settle "$SETTLE" -var steps "$STEPS" -log "$log" -echo none)
            if [[ $np == 1 ]]; then
                cmd=("$bin" "${args[@]}")
            else
                cmd=(mpirun --allow-run-as-root --bind-to core -np "$np" "$bin" "${args[@]}")
            fi
            rc=0
            (cd "$work" && timeout "$TIMEOUT" "${cmd[@]}") >"$log.out" 2>&1 || rc=$?
            # Last "Loop time of T on P procs for N steps with M atoms" = the timed run.
            line="$(grep 'Loop time of' "$log" 2>/dev/null | tail -n 1 || true)"
            if [[ $rc != 0 || -z $line ]]; then
                echo "$peer np=$np repeat $r: failed (rc $rc), see $log and $log.out"
                continue
            fi
            read -r t n m <<<"$(awk '{print $4, $9, $12}' <<<"$line")"
            ps="$(awk -v t="$t" -v n="$n" -v m="$m" 'BEGIN{printf "%.4f", n*m/t/1e6}')"
            printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$peer" "$np" "$r" "$t" "$n" "$ps" >>"$results"
            printf '%-8s np=%s repeat %s: %s steps x %s atoms in %s s = %s M particle-steps/s (load %s)\n' \
                "$peer" "$np" "$r" "$n" "$m" "$t" "$ps" "$(cut -d' ' -f1 /proc/loadavg)"
        done
    done
done

echo
printf '%-8s %5s %8s %12s %12s  %s\n' peer ranks runs "median MPS/s" "best MPS/s" "per core (median/ranks)"
for peer in $PEERS; do
    for np in $RANKS; do
        awk -F'\t' -v p="$peer" -v np="$np" '$1==p && $2==np {print $6}' "$results" | sort -g |
            awk -v p="$peer" -v np="$np" '{a[NR]=$1} END {
                if (NR == 0) exit;
                med = (NR % 2) ? a[(NR+1)/2] : 0.5*(a[NR/2]+a[NR/2+1]);
                printf "%-8s %5s %8d %12.3f %12.3f  %.3f\n", p, np, NR, med, a[NR], med/np }'
    done
done
echo "logs and results.tsv in $work"
