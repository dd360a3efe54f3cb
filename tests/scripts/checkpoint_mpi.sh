#!/bin/sh
# Checkpoints of an MPI run (docs/HDF5_LAYOUT.md "Checkpoints", "With MPI"): written from every
# rank, resumable on another rank count. Skipped (exit 77) in a build without MPI (MPIEXEC
# unset).
#   1. a 2-rank run with checkpoints, killed after its second checkpoint, resumed on 3 ranks and
#      on 1 rank: both complete, the rows before the checkpoint untouched; at the first frame
#      after the checkpoint they agree with the 2-rank run that was never killed to round-off
#      (positions within 1e-9 m);
#   2. a 1-process checkpoint resumed on 2 ranks for a few ms equals its 1-process resume
#      (checkpointed positions within 1e-12 m, ledger within 1e-9, the ledger closes); that
#      2-rank checkpoint resumed on 1 process equals the 1-process run again (1 → 2 → 1);
#   3. must fail: the same with rank 1's pair records left out of the 2-rank checkpoint
#      (DRUMBEAT_TEST_CHECKPOINT_DROP_RANK=1) differs from the 1-process run;
#   4. a branch (--from) on 2 ranks equals the branch on one process.
# Usage: checkpoint_mpi.sh SIM SCENE WORKDIR PYTHON
set -u
sim=$1 scene=$2 work=$3 py=$4
compare="$(cd "$(dirname "$0")" && pwd)/checkpoint_mpi_compare.py"
# MPIEXEC: the launcher and its options (e.g. "mpiexec --oversubscribe"); set by CMake in an
# MPI build.
mpiexec=${MPIEXEC:-}
[ -n "$mpiexec" ] || { echo "checkpoint_mpi: drumbeat-sim is not an MPI build: skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
args="--duration 0.3 --set output.checkpoint_interval=0.1 --threads 1"
$mpiexec -n 2 "$sim" "$scene" $args --out ref.h5 >ref.log 2>&1 || { echo "FAIL: 2-rank run"; exit 1; }
if ! "$py" -c 'import sys, h5py; sys.exit(0 if "checkpoint" in h5py.File("ref.h5", "r") else 1)'; then
    echo "FAIL: a 2-rank run wrote no checkpoint"
    exit 1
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
d = float(np.abs(a["frames/position"][k] - b["frames/position"][k]).max())
ok &= d < 1e-9
print(f"{sys.argv[1]}: first frame after the checkpoint differs by {d:.3g} m")
if not ok:
    print("FAIL:", sys.argv[1], "differs from the uninterrupted run beyond round-off")
sys.exit(0 if ok else 1)
PYEOF
done
# 2. 1 process -> 2 ranks -> 1 process, against one process throughout; 3. the must-fail twin.
DRUMBEAT_TEST_KILL_AT_TIME=0.25 "$sim" "$scene" $args --out one.h5 >one.log 2>&1
cp one.h5 two.h5 && cp one.h5 drop.h5
"$sim" --resume one.h5 --duration 0.203 >one-a.log 2>&1 || { echo "FAIL: 1-process resume"; exit 1; }
$mpiexec -n 2 "$sim" --resume two.h5 --duration 0.203 >two-a.log 2>&1 || { echo "FAIL: resume of a 1-process checkpoint on 2 ranks"; exit 1; }
DRUMBEAT_TEST_CHECKPOINT_DROP_RANK=1 $mpiexec -n 2 "$sim" --resume drop.h5 --duration 0.203 >drop-a.log 2>&1 || { echo "FAIL: resume on 2 ranks (drop)"; exit 1; }
"$py" "$compare" one.h5 two.h5 1e-12 || { echo "FAIL: 2-rank resume of a 1-process checkpoint"; bad=$((bad + 1)); }
"$sim" --resume one.h5 --duration 0.206 >one-b.log 2>&1 || { echo "FAIL: 1-process resume"; exit 1; }
for f in two drop; do
    "$sim" --resume $f.h5 --duration 0.206 >$f-b.log 2>&1 || { echo "FAIL: 1-process resume of $f.h5"; bad=$((bad + 1)); }
done
"$py" "$compare" one.h5 two.h5 1e-12 || { echo "FAIL: 1 -> 2 -> 1 ranks"; bad=$((bad + 1)); }
if "$py" "$compare" one.h5 drop.h5 1e-12; then
    echo "FAIL: a checkpoint without rank 1's pair records resumed as the whole one"
    bad=$((bad + 1))
fi
# 4. a branch on 2 ranks from that 1-process state equals the branch on one process.
"$sim" "$scene" --from one.h5 --duration 0.003 --threads 1 --out br1.h5 >br1.log 2>&1 || { echo "FAIL: 1-process branch"; exit 1; }
$mpiexec -n 2 "$sim" "$scene" --from one.h5 --duration 0.003 --threads 1 --out br2.h5 >br2.log 2>&1 || { echo "FAIL: branch on 2 ranks"; bad=$((bad + 1)); }
"$py" "$compare" br1.h5 br2.h5 1e-12 || { echo "FAIL: a branch on 2 ranks"; bad=$((bad + 1)); }
echo "checkpoint_mpi: $bad bad"
[ $bad -eq 0 ]
