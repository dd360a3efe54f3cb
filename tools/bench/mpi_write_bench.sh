#!/usr/bin/env bash
# mpi_write_bench.sh: the one run file of an MPI run written two ways, in interleaved rounds:
# through the event funnel (build/bin/mpi_funnel_bench: every rank's events to rank 0, merged
# by time, written by the run-file writer) and with parallel HDF5, collective and independent (tools/bench/mpi_phdf5_bench.cpp,
# compiled here against Debian's libhdf5-openmpi-dev: every rank writes its own slice). Prints
# each round's line and the medians. Not a timed test; a manual benchmark step (the project does
# not link the MPI build of HDF5).
#
#   RANKS=2 ROUNDS=3 EVENTS=4000000 BATCH=512 GATHER=128 tools/bench/mpi_write_bench.sh [BUILD]
#
# EVENTS: per rank; BATCH: events per rank per step; GATHER: steps between gathers (a frame).
set -euo pipefail
build=${1:-build}
ranks=${RANKS:-2}
rounds=${ROUNDS:-3}
args=(--events "${EVENTS:-4000000}" --batch "${BATCH:-512}" --gather "${GATHER:-128}")
here=$(cd "$(dirname "$0")" && pwd)
funnel=$build/bin/mpi_funnel_bench
[[ -x $funnel ]] || { echo "mpi_write_bench: $funnel not built (MPI support off?)" >&2; exit 2; }
inc=/usr/include/hdf5/openmpi
lib=/usr/lib/x86_64-linux-gnu/hdf5/openmpi
[[ -f $inc/hdf5.h ]] || { echo "mpi_write_bench: parallel HDF5 absent (apt-get install libhdf5-openmpi-dev)" >&2; exit 2; }
phdf5=$(mktemp -d)/mpi_phdf5_bench
trap 'rm -rf "$(dirname "$phdf5")"' EXIT
mpicxx -std=c++20 -O2 -I"$inc" "$here/mpi_phdf5_bench.cpp" -L"$lib" -Wl,-rpath,"$lib" -lhdf5 -o "$phdf5"
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1} OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
out=$(mktemp)
for ((k = 0; k < rounds; ++k)); do
  mpirun --oversubscribe -n "$ranks" "$funnel" "${args[@]}" | tee -a "$out"
  mpirun --oversubscribe -n "$ranks" "$phdf5" "${args[@]}" | tee -a "$out"
  mpirun --oversubscribe -n "$ranks" "$phdf5" "${args[@]}" --independent | tee -a "$out"
done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
for way in funnel phdf5 phdf5-independent; do
  grep "^$way " "$out" | sed 's/.*events_per_s=\([^ ]*\).*/\1/' | sort -g |
    awk -v w="$way" '{v[NR]=$1} END {m = NR % 2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2;
      printf "%s median %.3g events/s over %d rounds\n", w, m, NR}'
done
rm -f "$out"
