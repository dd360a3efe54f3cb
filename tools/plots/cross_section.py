#!/usr/bin/python3
"""Cross-sections of the bed at one frame: the particles whose centres lie in an axial slab,
seen along the drum axis (x–y), media and abrasive in two colours, drawn to scale (circle
radius = particle radius), with the drum outline. One panel per slab, so a radial core (or its
absence) is seen directly, slab by slab along the axis.

Usage: cross_section.py RUN.h5 [--time T] [--slab A:B ...] --out cross-section.png
  --time   the frame nearest T (s; default the last frame)
  --slab   z range as fractions of the drum length (default 0:0.03 0.485:0.515 0.97:1, about one
           media diameter thick in the paper drums, so few particles hide others)
"""
import argparse

import numpy as np

import plotlib
from plotlib import plt


def parse_slab(text):
    try:
        a, b = (float(v) for v in text.split(":"))
    except ValueError:
        plotlib.fail(f"--slab {text}: expected A:B, fractions of the drum length with 0 <= A < B <= 1")
    if not 0.0 <= a < b <= 1.0:
        plotlib.fail(f"--slab {text}: allowed 0 <= A < B <= 1 (fractions of the drum length)")
    return a, b


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="drumbeat run file (HDF5)")
    p.add_argument("--time", type=float, help="frame nearest this time (s; default the last)")
    p.add_argument("--slab", action="append", help="z range A:B in fractions of L (repeatable)")
    p.add_argument("--out", default="cross-section.png", help="output PNG (default cross-section.png)")
    args = p.parse_args()
    slabs = [parse_slab(s) for s in (args.slab or ["0:0.03", "0.485:0.515", "0.97:1"])]
    run = plotlib.open_module_run(args.run)
    times = run.frame_times
    if len(times) == 0:
        plotlib.fail(f"{args.run}: no frames; expected a run file with at least one frame")
    k = len(times) - 1 if args.time is None else int(np.argmin(np.abs(times - args.time)))
    frame = run.frames(window=(times[k], np.nextafter(times[k], np.inf)))
    x = frame["position"][0].astype("f8")
    species = frame["species"]
    radius = frame["radius"].astype("f8")
    roles = [s["role"] for s in run.species]
    big_r = 0.5 * run.drum["diameter"]
    length = run.drum["length"]
    run_id = run.run_id
    media = np.array([roles[s] == "media" for s in species])
    fig, axes = plt.subplots(1, len(slabs), figsize=(4.2 * len(slabs), 4.4), squeeze=False)
    for ax, (a, b) in zip(axes[0], slabs):
        sel = (x[:, 2] >= a * length) & (x[:, 2] < b * length)
        for mask, colour, label in [(sel & ~media, "tab:orange", "abrasive"), (sel & media, "tab:blue", "media")]:
            for c in np.nonzero(mask)[0]:
                ax.add_patch(plt.Circle((x[c, 0], x[c, 1]), radius[c], color=colour, lw=0, alpha=0.7))
            ax.plot([], [], "o", color=colour, label=f"{label} ({int(mask.sum())})")
        ax.add_patch(plt.Circle((0, 0), big_r, fill=False, color="k", lw=0.8))
        n = int(sel.sum())
        frac = float((radius[sel & media] ** 3).sum() / (radius[sel] ** 3).sum()) if n else float("nan")
        ax.set_title(f"z/L in [{a:g}, {b:g}): media {frac:.2f} by volume", fontsize=9)
        ax.set_xlim(-big_r * 1.02, big_r * 1.02)
        ax.set_ylim(-big_r * 1.02, big_r * 0.3)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.legend(loc="upper right", fontsize=8)
    axes[0][0].set_ylabel("y (m)")
    fig.suptitle(f"cross-sections at t = {times[k]:.2f} s — run {plotlib.short_run(run_id)}")
    plotlib.save(fig, args.out)


if __name__ == "__main__":
    main()
