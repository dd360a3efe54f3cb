#!/usr/bin/python3
"""Total RRTE per sliding window against SI (the paper's Fig. 9) from the JSON of
`drumbeat-analyze timeseries`: a scatter coloured by window centre time, and both against time.

Usage: rrte_vs_si.py TIMESERIES.json --out rrte-vs-si.png
"""
import argparse

import numpy as np

import plotlib
from plotlib import plt


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("timeseries", help="JSON of drumbeat-analyze timeseries")
    p.add_argument("--out", default="rrte-vs-si.png", help="output PNG (default rrte-vs-si.png)")
    args = p.parse_args()
    d = plotlib.load_json(args.timeseries, "timeseries", ["points", "width", "step"])[0]
    pts = [q for q in d["points"] if q.get("si") is not None and q.get("total_rrte") is not None]
    if not pts:
        plotlib.fail(f"{args.timeseries}: no point with both SI and total RRTE; expected a run longer than --width")
    t = np.array([q["t"] for q in pts], dtype=float)
    si = np.array([q["si"] for q in pts], dtype=float)
    rr = np.array([q["total_rrte"] for q in pts], dtype=float)
    unit = "W per particle" if d.get("time_norm", "duration") == "duration" else "J per particle per frame"
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    sc = a1.scatter(si, rr, c=t, cmap="viridis", s=25)
    fig.colorbar(sc, ax=a1).set_label("window centre t (s)")
    a1.set_xlabel("segregation index SI (1 = segregated, 0 = mixed)")
    a1.set_ylabel(f"total RRTE ({unit})")
    a1.grid(alpha=0.3)
    a1.set_title("total RRTE against SI")
    a2.plot(t, rr, "o-", ms=3, color="C0")
    a2.set_xlabel("window centre t (s)")
    a2.set_ylabel(f"total RRTE ({unit})", color="C0")
    a3 = a2.twinx()
    a3.plot(t, si, "s-", ms=3, color="C3")
    a3.set_ylabel("SI", color="C3")
    a3.set_ylim(-0.02, 1.02)
    a2.grid(alpha=0.3)
    a2.set_title("both over time")
    fig.suptitle(f"run {plotlib.short_run(d.get('run'))}: windows of {d['width']:.3g} s every {d['step']:.3g} s, "
                 f"pairs {','.join(d.get('pairs', []))}")
    plotlib.save(fig, args.out)


if __name__ == "__main__":
    main()
