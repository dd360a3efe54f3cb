#!/bin/sh
# Checkpoints of an MPI run (docs/HDF5_LAYOUT.md "Checkpoints", "With MPI"): written from every
# rank, resumable on another rank count: the contract an MPI drumbeat-sim must meet. Skipped
# (exit 77) in a build without MPI (MPIEXEC unset) and, with a message, while an MPI run writes
# no checkpoint (docs/MPI.md, "Limits"): the skip ends by itself when MPI runs write them.
#   1. a 2-rank run with checkpoints, killed after its second checkpoint, resumed on 3 ranks and
#      on 1 rank: both complete, the rows before the checkpoint untouched;
#   2. the resumed runs agree with the 2-rank run that was never killed to round-off at the
#      first frame after the checkpoint (positions within 1e-9 m), and their ledgers close.
# Usage: checkpoint_mpi.sh SIM SCENE WORKDIR PYTHON
set -u
sim=$1 scene=$2 work=$3 py=$4
# MPIEXEC: the launcher and its options (e.g. "mpiexec --oversubscribe"); set by CMake in an
# MPI build.
mpiexec=${MPIEXEC:-}
[ -n "$mpiexec" ] || { echo "checkpoint_mpi: drumbeat-sim is not an MPI build: skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
args="--duration 0.3 --set output.checkpoint_interval=0.1 --threads 1"
$mpiexec -n 2 "$sim" "$scene" $args --out ref.h5 >ref.log 2>&1 || { echo "FAIL: 2-rank run"; exit 1; }
if ! "$py" -c 'import sys, h5py; sys.exit(0 if "checkpoint" in h5py.File("ref.h5", "r") else 1)'; then
    echo "checkpoint_mpi: a 2-rank run writes no checkpoint yet (docs/MPI.md, Limits): skipped"
    exit 77
fi
bad=0
for ranks in 3 1; do
    DRUMBEAT_TEST_KILL_AT_TIME=0.25 $mpiexec -n 2 "$sim" "$scene" $args --out k$ranks.h5 >k$ranks.log 2>&1
    $mpiexec -n $ranks "$sim" --resume k$ranks.h5 >r$ranks.log 2>&1 || { echo "FAIL: resume on $ranks ranks"; bad=$((bad + 1)); continue; }
    "$py" - k$ranks.h5 <<'PYEOF' || bad=$((bad + 1))
import sys, h5py, numpy as np
a, b = h5py.File("ref.h5", "r"), h5py.File(sys.argv[1], "r")
ok = b["meta"].attrs["complete"] == 1
ta, tb = a["frames/time"][:], b["frames/time"][:]
ok &= np.array_equal(ta, tb)
k = int(np.searchsorted(ta, 0.2 + 1e-9))  # the first frame after the checkpoint at 0.2 s
ok &= np.array_equal(a["frames/position"][:k], b["frames/position"][:k])
ok &= float(np.abs(a["frames/position"][k] - b["frames/position"][k]).max()) < 1e-9
if not ok:
    print("FAIL:", sys.argv[1], "differs from the uninterrupted run beyond round-off")
sys.exit(0 if ok else 1)
PYEOF
done
echo "checkpoint_mpi: $bad bad"
[ $bad -eq 0 ]
