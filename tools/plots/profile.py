#!/usr/bin/python3
"""Axial media-fraction profile over time: phi_k(t), the media share of the particles in each
axial slab k, from the `media_fraction` and `slab_centre` fields of the JSON of
`drumbeat-analyze si` (empty slabs masked), as a time x z heat map.

Usage: profile.py SI.json --out profile.png
"""
import argparse

import numpy as np

import plotlib
from plotlib import plt


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("si", help="JSON of drumbeat-analyze si")
    p.add_argument("--out", default="profile.png", help="output PNG (default profile.png)")
    args = p.parse_args()
    d = plotlib.load_json(args.si, "si", ["frames"])[0]
    frames = [fr for fr in d["frames"] if fr.get("media_fraction") is not None]
    if not frames:
        plotlib.fail(f"{args.si}: no frame carries 'media_fraction'; expected the si JSON with the axial profile")
    times = np.array([fr["time"] for fr in frames], dtype=float)
    n = len(frames[0]["media_fraction"])
    if any(len(fr["media_fraction"]) != n for fr in frames):
        plotlib.fail(f"{args.si}: frames have different numbers of slabs")
    phi = np.ma.masked_invalid(np.array(
        [[np.nan if v is None else float(v) for v in fr["media_fraction"]] for fr in frames], dtype=float))
    centres = frames[0].get("slab_centre")
    if centres is not None and len(centres) == n and n > 1:
        zc = np.asarray(centres, dtype=float)
        h = zc[1] - zc[0]
        z0, z1, zlabel = zc[0] - h / 2, zc[-1] + h / 2, "z, along the axis (m)"
    else:
        z0, z1, zlabel = 0, n, "axial slab k"
    if times.size > 1:
        dt = np.diff(times).mean()
        t0, t1 = times[0] - dt / 2, times[-1] + dt / 2
    else:
        t0, t1 = times[0] - 0.5, times[0] + 0.5
    cmap = plt.get_cmap("coolwarm").copy()
    cmap.set_bad("0.85")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    im = ax.imshow(phi.T, origin="lower", aspect="auto", extent=[t0, t1, z0, z1], cmap=cmap, vmin=0, vmax=1,
                   interpolation="nearest")
    cb = fig.colorbar(im, ax=ax)
    cb.set_label("media fraction φ (media / all particles in the slab)")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(zlabel)
    ax.set_title(f"axial media-fraction profile — run {plotlib.short_run(d.get('run'))}, {n} slabs; grey = empty slab")
    plotlib.save(fig, args.out)


if __name__ == "__main__":
    main()
