#!/bin/sh
# A sparse run on ranks: two spheres that start in different slabs with no pair in the
# neighbour list (on 3 ranks one rank owns none) and meet across a slab face. On 2 and 3 ranks
# the run must end (no hang, no MPI error) and equal one process: every frame's positions within
# 1e-12 m, the one event at the same time with the same energy (1e-9 relative).
# Usage: mpi_sparse.sh MPIRUN SIM SCENE DIR PYTHON
set -u
mpirun=$1 sim=$2 scene=$3 dir=$4 py=$5
mkdir -p "$dir" && cd "$dir" || exit 1
rm -f one.h5 r2.h5 r3.h5
"$sim" "$scene" --threads 1 --out one.h5 >one.log 2>&1 || { echo "FAIL: one process: exit $?"; cat one.log; exit 1; }
for r in 2 3; do
    timeout 60 "$mpirun" --oversubscribe -n $r "$sim" "$scene" --threads 1 --out r$r.h5 >r$r.log 2>&1
    rc=$?
    [ $rc -eq 0 ] || { echo "FAIL: $r ranks: exit $rc (124: a hang)"; tail -5 r$r.log; exit 1; }
    "$py" - "$r" <<'PYEOF' || exit 1
import sys, h5py, numpy as np
r = sys.argv[1]
a, b = h5py.File("one.h5", "r"), h5py.File(f"r{r}.h5", "r")
pa, pb = a["frames/position"][:], b["frames/position"][:]
ok = pa.shape == pb.shape and pa.shape[0] > 2
dx = float(np.abs(pa - pb).max()) if ok else float("inf")
ta, tb = a["events/time"][:], b["events/time"][:]
ea, eb = a["events/energy"][:], b["events/energy"][:]
ok = ok and dx <= 1e-12 and len(ta) == 1 and np.array_equal(ta, tb)
ok = ok and len(eb) == 1 and abs(float(eb[0]) - float(ea[0])) <= 1e-9 * abs(float(ea[0]))
print(f"{r} ranks: frames {pb.shape[0]}, max position difference {dx:.3g} m, events {len(tb)} (one process {len(ta)})")
sys.exit(0 if ok else 1)
PYEOF
done
echo "mpi_sparse: ok"
