#!/usr/bin/python3
"""Collision-energy spectra per pair type from the JSON of `drumbeat-analyze spectrum`:
events per logarithmic energy bin divided by the bin width (events per J), log-log axes,
one line per pair; one figure per window.

Usage: spectrum.py SPECTRUM.json --out spectrum.png   (PREFIX-<k>.png for several windows)
"""
import argparse

import numpy as np

import plotlib
from plotlib import plt


def plot_one(d, path, out):
    edges = np.asarray(d["edges"], dtype=float)
    if edges.ndim != 1 or edges.size < 2:
        plotlib.fail(f"{path}: field 'edges' is not a list of bin edges")
    centres = np.sqrt(edges[:-1] * edges[1:])
    widths = np.diff(edges)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    drawn = 0
    for h in d["histograms"]:
        counts = np.asarray(h["counts"], dtype=float)
        if counts.size != centres.size:
            plotlib.fail(f"{path}: pair {h.get('pair')}: {counts.size} counts for {centres.size} bins")
        keep = counts > 0
        if not keep.any():
            continue
        total = int(counts.sum())
        ax.loglog(centres[keep], counts[keep] / widths[keep], marker=".", label=f"{h['pair']} ({total} events)")
        drawn += 1
    if drawn == 0:
        ax.text(0.5, 0.5, "no events in the window", transform=ax.transAxes, ha="center")
    else:
        ax.legend(fontsize=8)
    ax.set_xlabel("dissipated energy per event E (J)")
    ax.set_ylabel("events per energy, dN/dE (1/J)")
    ax.grid(alpha=0.3, which="both")
    ax.set_title(f"energy spectra — run {plotlib.short_run(d.get('run'))}, window "
                 f"{plotlib.fmt_window(d['window'])}, {d.get('bins', len(centres))} log bins")
    plotlib.save(fig, out)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("spectrum", help="JSON of drumbeat-analyze spectrum (object or array)")
    p.add_argument("--out", default="spectrum.png", help="output PNG (default spectrum.png)")
    args = p.parse_args()
    results = plotlib.load_json(args.spectrum, "spectrum", ["edges", "histograms", "window"])
    prefix = args.out[:-4] if args.out.endswith(".png") else args.out
    for k, d in enumerate(results):
        plot_one(d, args.spectrum, f"{prefix}.png" if len(results) == 1 else f"{prefix}-{k}.png")


if __name__ == "__main__":
    main()
