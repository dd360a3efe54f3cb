"""Compares the end of two run files (tests/scripts/checkpoint_mpi.sh).

Usage: checkpoint_mpi_compare.py A.h5 B.h5 POSITION_TOLERANCE_M
The latest committed checkpoint of each file (float64, in id order) gives the positions; the
last /ledger row gives the sums. Exit 0 when both files end at the same time with as many
events (none lost or doubled at a checkpoint taken between frames), the positions
agree within the tolerance, every ledger column within 1e-9 of its scale, and B's ledger
closes (drive work = change of mechanical + elastic energy + dissipated, within 1 % of the
larger of the drive work and the dissipated energy); 1 otherwise. Prints the figures.
"""
import sys

import h5py
import numpy as np


def latest(f):
    g = f["checkpoint"]
    s = int(g.attrs["committed"])
    slot = g[f"slot_{(s - 1) % 2}"]
    order = np.argsort(slot["particle_id"][:, 0])
    return float(slot.attrs["time"]), slot["particle_position"][:][order]


def closure(f):
    led = f["ledger"]
    mech = sum(led[k][:] for k in ("kinetic", "rotational", "gravitational", "elastic"))
    diss = sum(led[k][:] for k in ("dissipated_normal", "dissipated_tangential",
                                    "dissipated_rolling"))
    work = led["drive_work"][:]
    d_work, d_diss = work[-1] - work[0], diss[-1] - diss[0]
    defect = d_work - (mech[-1] - mech[0]) - d_diss
    return abs(defect) / max(abs(d_work), abs(d_diss), 1e-300)


a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
tol = float(sys.argv[3])
ta, xa = latest(a)
tb, xb = latest(b)
ok = ta == tb and xa.shape == xb.shape
dx = float(np.abs(xa - xb).max()) if xa.shape == xb.shape else float("inf")
ok &= dx <= tol
na, nb = len(a["events/time"]), len(b["events/time"])
ok &= na == nb
worst = 0.0
for k in a["ledger"]:
    va, vb = a["ledger"][k][-1], b["ledger"][k][-1]
    scale = max(abs(va), abs(vb), 1e-12)
    worst = max(worst, abs(va - vb) / scale)
ok &= worst <= 1e-9
c = closure(b)
ok &= c < 0.01
print(f"{sys.argv[1]} vs {sys.argv[2]}: t = {ta:.6g} / {tb:.6g} s, positions differ by {dx:.3g} m,"
      f" events {na} / {nb},"
      f" ledger by {worst:.3g} relative, closure of the second {100 * c:.3g} %")
sys.exit(0 if ok else 1)
