#!/usr/bin/python3
"""SI(t), the ACNN segregation index per frame (the paper's Fig. 6), from the JSON of
`drumbeat-analyze si`, for one or several runs (one line each; 1 = segregated, 0 = mixed).

Usage: si.py SI.json [SI2.json ...] [--label NAME ...] --out si.png
"""
import argparse

import plotlib
from plotlib import plt


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("si", nargs="+", help="JSON of drumbeat-analyze si, one per run")
    p.add_argument("--label", action="append", default=[], help="legend label per file (default the run id)")
    p.add_argument("--out", default="si.png", help="output PNG (default si.png)")
    args = p.parse_args()
    if args.label and len(args.label) != len(args.si):
        plotlib.fail(f"--label: {len(args.label)} labels for {len(args.si)} files; allowed: none or one per file")
    fig, ax = plt.subplots(figsize=(7, 4.2))
    methods = set()
    for k, path in enumerate(args.si):
        d = plotlib.load_json(path, "si", ["frames", "method"])[0]
        pts = [(fr["time"], fr["si"]) for fr in d["frames"] if fr.get("si") is not None]
        if not pts:
            plotlib.fail(f"{path}: no frame with a defined SI; expected a run with frames")
        t, s = zip(*pts)
        label = args.label[k] if args.label else f"run {plotlib.short_run(d.get('run'))}"
        ax.plot(t, s, marker="o", ms=3, label=label)
        methods.add(f"{d['method']}, {d.get('slabs', '?')} slabs")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("segregation index SI (1 = segregated, 0 = mixed)")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"SI(t) — method {'; '.join(sorted(methods))}")
    plotlib.save(fig, args.out)


if __name__ == "__main__":
    main()
