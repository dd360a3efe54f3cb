#!/bin/sh
# The banded drum (6 mm beads in one axial half, 12 mm balls in the other) on 2 and 3 ranks
# with work-balanced slabs (decomposition.balance = "work") against one process: every frame's
# positions within 1e-12 m, the same events (time, particle ids, kind, pair; energy within 1e-6
# relative: it is stored as a float).
# Usage: mpi_banded.sh MPIRUN SIM SCENE DIR PYTHON
set -u
mpirun=$1 sim=$2 scene=$3 dir=$4 py=$5
mkdir -p "$dir" && cd "$dir" || exit 1
rm -f one.h5 r2.h5 r3.h5
set -- --duration 0.04 --set output.frame_interval=0.01 --set output.event_ids=true --threads 1
"$sim" "$scene" "$@" --out one.h5 >one.log 2>&1 || { echo "FAIL: one process: exit $?"; cat one.log; exit 1; }
for r in 2 3; do
    timeout 100 "$mpirun" --oversubscribe -n $r "$sim" "$scene" "$@" \
        --set 'decomposition={"balance": "work"}' --out r$r.h5 >r$r.log 2>&1
    rc=$?
    [ $rc -eq 0 ] || { echo "FAIL: $r ranks: exit $rc (124: a hang)"; tail -5 r$r.log; exit 1; }
    "$py" - "$r" <<'PYEOF' || exit 1
import sys, h5py, numpy as np
r = sys.argv[1]
a, b = h5py.File("one.h5", "r"), h5py.File(f"r{r}.h5", "r")
pa, pb = a["frames/position"][:], b["frames/position"][:]
ok = pa.shape == pb.shape and pa.shape[0] > 3
dx = float(np.abs(pa - pb).max()) if ok else float("inf")
def keyed(f):
    t, e = f["events/time"][:], f["events/energy"][:]
    ids, kind, pair = f["events/ids"][:], f["events/kind"][:], f["events/pair"][:]
    rows = sorted(zip(t.tolist(), [tuple(q) for q in ids.tolist()], kind.tolist(),
                      pair.tolist(), e.tolist()))
    return rows
ka, kb = keyed(a), keyed(b)
same = len(ka) == len(kb) and len(ka) > 100 and all(
    x[:4] == y[:4] and abs(x[4] - y[4]) <= 1e-6 * max(abs(x[4]), abs(y[4]), 1e-30)
    for x, y in zip(ka, kb))
ok = ok and dx <= 1e-12 and same
print(f"{r} ranks (work): frames {pb.shape[0]}, max position difference {dx:.3g} m, "
      f"events {len(kb)} (one process {len(ka)}), same events {same}")
sys.exit(0 if ok else 1)
PYEOF
done
echo "mpi_banded: ok"
