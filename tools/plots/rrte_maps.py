#!/usr/bin/python3
"""Radial-section and axial-section RRTE heat maps (the paper's Figs. 7-8) from the JSON of
`drumbeat-analyze rrte` (one map pair per grid x window). Undefined cells (null) are masked
(grey); the radial map carries the drum outline. Cartesian grids span [-D/2, D/2]^2 x [0, L]
(i along x, j along y, k along z; docs/ANALYSIS.md); cylindrical ones are drawn as ring sectors.

Usage: rrte_maps.py RRTE.json --info INFO.json --out PREFIX
  writes PREFIX.png (one result) or PREFIX-<k>.png (several results).
D and L come from --info (JSON of `drumbeat-analyze info`) or --run (the run file); without
either the maps are drawn in cell units.
"""
import argparse

import numpy as np

import plotlib
from plotlib import plt


def drum_size(args, result):
    if args.info:
        info = plotlib.load_json(args.info, "info", ["drum"])[0]
        return float(info["drum"]["diameter"]), float(info["drum"]["length"]), True
    if args.run:
        with plotlib.open_run(args.run) as f:
            a = f["meta"].attrs
            return float(a["drum_diameter"]), float(a["drum_length"]), True
    n = result["grid"]["n"]
    return float(n), float(result["grid"]["axial"]), False


def as_masked(rows, name, path):
    try:
        a = np.array([[np.nan if v is None else float(v) for v in row] for row in rows], dtype=float)
    except (TypeError, ValueError):
        plotlib.fail(f"{path}: field '{name}' is not a table of numbers or null")
    if a.ndim != 2:
        plotlib.fail(f"{path}: field '{name}' is not a 2-D table")
    return np.ma.masked_invalid(a)


def plot_result(result, path, args, out):
    radial = as_masked(result["radial"], "radial", path)
    axial = as_masked(result["axial"], "axial", path)
    d, length, metric = drum_size(args, result)
    r = d / 2
    unit = "m" if metric else "cells"
    grid = result["grid"]
    kind = grid.get("kind", "cartesian")
    tn = result.get("time_norm", "duration")
    cunit = "W per particle" if tn == "duration" else "J per particle per frame"
    if result.get("normalize") == "none":
        cunit = "W" if tn == "duration" else "J per frame"
    vals = np.concatenate([radial.compressed(), axial.compressed()])
    vmax = float(vals.max()) if vals.size else 1.0
    vmax = vmax if vmax > 0 else 1.0
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("0.85")

    fig, (ax_r, ax_a) = plt.subplots(1, 2, figsize=(12, 5.2), gridspec_kw={"width_ratios": [1, 1.3]})
    if kind == "cylindrical":
        n_r, n_t = radial.shape
        rr = np.linspace(0, r, n_r + 1)
        tt = np.linspace(0, 2 * np.pi, n_t + 1)
        tg, rg = np.meshgrid(tt, rr)
        im = ax_r.pcolormesh(rg * np.cos(tg), rg * np.sin(tg), radial, cmap=cmap, vmin=0, vmax=vmax)
        gtxt = f"cyl {n_r}x{n_t}x{grid['axial']}"
    else:
        im = ax_r.imshow(radial.T, origin="lower", extent=[-r, r, -r, r], cmap=cmap, vmin=0, vmax=vmax,
                         interpolation="nearest")
        gtxt = f"{grid['n']}x{grid['n']}x{grid['axial']}"
    ax_r.add_patch(plt.Circle((0, 0), r, fill=False, color="k", lw=1.5))
    ax_r.set_xlim(-1.05 * r, 1.05 * r)
    ax_r.set_ylim(-1.05 * r, 1.05 * r)
    ax_r.set_aspect("equal")
    ax_r.set_xlabel(f"x ({unit})")
    ax_r.set_ylabel(f"y, vertical ({unit})")
    ax_r.set_title("radial section (sum over z)")

    if kind == "cylindrical":
        ax_a.imshow(axial, origin="lower", extent=[0, length, 0, r], cmap=cmap, vmin=0, vmax=vmax,
                    aspect="auto", interpolation="nearest")
        ax_a.set_ylabel(f"r ({unit})")
    else:
        ax_a.imshow(axial, origin="lower", extent=[0, length, -r, r], cmap=cmap, vmin=0, vmax=vmax,
                    aspect="equal", interpolation="nearest")
        ax_a.set_ylabel(f"x ({unit})")
    ax_a.set_xlabel(f"z, along the axis ({unit})")
    ax_a.set_title("axial section (sum over y)" if kind != "cylindrical" else "axial section (sum over θ)")
    cb = fig.colorbar(im, ax=[ax_r, ax_a], shrink=0.85)
    cb.set_label(f"RRTE ({cunit})")
    pairs = ",".join(result.get("pairs", []))
    fig.suptitle(f"RRTE map — run {plotlib.short_run(result.get('run'))}, grid {gtxt}, window "
                 f"{plotlib.fmt_window(result['window'])}, pairs {pairs}\ngrey = undefined cell; "
                 f"total RRTE {result.get('total_rrte') or float('nan'):.3g}")
    plotlib.save(fig, out)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rrte", help="JSON of drumbeat-analyze rrte (object or array)")
    p.add_argument("--info", help="JSON of drumbeat-analyze info (drum diameter, length)")
    p.add_argument("--run", help="run file (HDF5) to read the drum size from instead of --info")
    p.add_argument("--out", default="rrte-map", help="output PNG prefix (default rrte-map)")
    args = p.parse_args()
    results = plotlib.load_json(args.rrte, "rrte", ["grid", "window", "radial", "axial"])
    prefix = args.out[:-4] if args.out.endswith(".png") else args.out
    for k, res in enumerate(results):
        plot_result(res, args.rrte, args, f"{prefix}.png" if len(results) == 1 else f"{prefix}-{k}.png")


if __name__ == "__main__":
    main()
