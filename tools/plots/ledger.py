#!/usr/bin/python3
"""Energy ledger of a run: drive power against dissipation rate over time, from /ledger of the
run file (docs/HDF5_LAYOUT.md). Both are finite differences between ledger rows of cumulative
energies: P_drive = d(drive_work)/dt, P_diss = d(dissipated_normal + _tangential + _rolling)/dt
(W), plotted at the midpoints; the difference is the rate of change of the mechanical + elastic
energy of the particles.

Usage: ledger.py RUN.h5 --out ledger.png
"""
import argparse

import numpy as np

import plotlib
from plotlib import plt

COLUMNS = ["time", "drive_work", "dissipated_normal", "dissipated_tangential", "dissipated_rolling"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="drumbeat run file (HDF5)")
    p.add_argument("--out", default="ledger.png", help="output PNG (default ledger.png)")
    args = p.parse_args()
    with plotlib.open_run(args.run) as f:
        if "ledger" not in f:
            plotlib.fail(f"{args.run}: no /ledger group; expected a drumbeat run file with a ledger")
        missing = [c for c in COLUMNS if c not in f["ledger"]]
        if missing:
            plotlib.fail(f"{args.run}: /ledger lacks {', '.join(missing)}")
        col = {c: np.asarray(f["ledger"][c][()], dtype=float) for c in COLUMNS}
        run_id = f["meta"].attrs.get("run_id", "")
    t = col["time"]
    if t.size < 2:
        plotlib.fail(f"{args.run}: /ledger has {t.size} row(s); need at least 2 for a rate")
    dt = np.diff(t)
    ok = dt > 0
    tm = (0.5 * (t[:-1] + t[1:]))[ok]
    drive = (np.diff(col["drive_work"])[ok]) / dt[ok]
    parts = {k: np.diff(col[f"dissipated_{k}"])[ok] / dt[ok] for k in ("normal", "tangential", "rolling")}
    diss = parts["normal"] + parts["tangential"] + parts["rolling"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(tm, drive, lw=2, label="drive power d(drive_work)/dt")
    ax.plot(tm, diss, lw=2, label="dissipation rate (sum)")
    for k, v in parts.items():
        ax.plot(tm, v, lw=0.8, ls="--", label=f"  {k}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("power (W)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    work = col["drive_work"][-1] - col["drive_work"][0]
    dis = sum(col[f"dissipated_{k}"][-1] - col[f"dissipated_{k}"][0] for k in ("normal", "tangential", "rolling"))
    ax.set_title(f"energy ledger — run {plotlib.short_run(run_id)}: drive work {work:.3g} J, "
                 f"dissipated {dis:.3g} J over {t[-1] - t[0]:.3g} s")
    plotlib.save(fig, args.out)


if __name__ == "__main__":
    main()
