#!/usr/bin/env python3
"""Ghosts and communication of axial slabs against recursive coordinate bisection, measured on
the particle positions of a run file's frame.

For one frame of RUN.h5 (docs/HDF5_LAYOUT.md: /frames/position, the species of /particles and
the scene of /meta/scene) the tool lists every pair the engine's neighbour list would hold,

    |x_i - x_j| < r_i + r_j + s        (s = skin: 0.3 x the smallest species radius unless
                                        --skin; sim/src/simulation.cpp default_skin)

exactly (a uniform cell grid of edge 2 r_max + s in numpy, no approximation), and for each
decomposition into R ranks applies the engine's rules (sim/mpi/src/mpi_domain.cpp,
ghost_exchange.cpp): a pair is evaluated by the owner of its particle of smaller id; a ghost of
rank r is a particle another rank owns that one of r's evaluated pairs reaches (a rank lists its
slab and a halo of 2 r_max + s, which holds every pair that reaches its particles: the whole
list gives the same ghosts). Per step each ghost costs 72 B forward (x, v, w from its owner)
and 48 B back (its force and torque), so the ghost exchange sends 120 B per ghost (docs/MPI.md,
"Communication"). The two-sided count (a
particle is a ghost of every other rank whose particles it is listed with: the halo a scheme
without the smaller-id rule, or one that migrates particles with their full halo, holds) is
printed beside it.

Decompositions:
  slabs   the engine's: z cut at the particle-count quantiles (bound k = the (k N / R)-th z).
  rcb     recursive coordinate bisection, count balanced: a set of particles for ranks
          [r0, r0 + k) is cut at its floor(k/2)/k count quantile along the longest extent of
          the set's bounding box, the lower part to the first floor(k/2) ranks.
  rcb-cycle  the same with the axis alternating z, x, y by depth (the textbook scheme).

Usage:
    tools/bench/decomposition_ghosts.py RUN.h5 [--frame -1] [--ranks 2,3,4,8,16,32,64]
        [--schemes slabs,rcb,rcb-cycle] [--skin S] [--json OUT.json]

With HDF5_USE_FILE_LOCKING=FALSE a file that another process is writing can be read (the
latest complete frame). Exit 2 on bad input (file, frame, ranks).
"""
import argparse
import json
import sys

import numpy as np

B_FORWARD = 72  # x, v, w: 9 doubles per ghost and step
B_REVERSE = 48  # f, t: 6 doubles per ghost and step


def fail(msg):
    print(f"decomposition_ghosts: error: {msg}", file=sys.stderr)
    sys.exit(2)


def load_frame(path, frame):
    """(time, x (N, 3) f8, radius (N,) f8, default skin) of one frame of a run file."""
    import h5py

    try:
        h = h5py.File(path, "r")
    except OSError as e:
        fail(f"{path}: cannot open ({e})")
    with h:
        if "frames/position" not in h:
            fail(f"{path}: no /frames/position")
        pos = h["frames/position"]
        count = min(pos.shape[0], h["frames/time"].shape[0])
        if count == 0:
            fail(f"{path}: no frame written yet")
        if not -count <= frame < count:
            fail(f"{path}: --frame {frame}: allowed {-count} to {count - 1}")
        f = frame % count
        x = np.asarray(pos[f], dtype=np.float64)
        t = float(h["frames/time"][f])
        try:
            scene = json.loads(h["meta/scene"][()])
            species = np.asarray(h["particles/species"][:])
            radii = np.array([0.5 * s["diameter"] for s in scene["species"]])
        except (KeyError, ValueError, TypeError) as e:
            fail(f"{path}: no readable /meta/scene species or /particles/species ({e})")
    if len(species) != len(x) or (len(species) and species.max() >= len(radii)):
        fail(f"{path}: /particles/species does not match the frame or the scene's species")
    return t, x, radii[species], 0.3 * radii.min(), scene.get("name", "?")


def neighbour_pairs(x, radius, skin, chunk=262144):
    """Every pair (i < j) with |x_i - x_j|^2 < (r_i + r_j + skin)^2, from a cell grid of edge
    2 r_max + skin (each pair is in its cell or one of the 26 around it). Exact."""
    n = len(x)
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    edge = 2.0 * radius.max() + skin
    c = np.floor((x - x.min(axis=0)) / edge).astype(np.int64) + 1  # a layer of empty cells
    dims = c.max(axis=0) + 2
    key = (c[:, 0] * dims[1] + c[:, 1]) * dims[2] + c[:, 2]
    order = np.argsort(key, kind="stable")
    count = np.bincount(key, minlength=int(np.prod(dims)))
    start = np.concatenate(([0], np.cumsum(count)[:-1]))
    # the cell itself and 13 of its 26 neighbours: every pair of cells once
    offsets = [(0, 0, 0)] + [(a, b, d) for a in (-1, 0, 1) for b in (-1, 0, 1) for d in (-1, 0, 1)
                             if (a, b, d) > (0, 0, 0)]
    out = []
    for a, b, d in offsets:
        shift = (a * dims[1] + b) * dims[2] + d
        for lo in range(0, n, chunk):
            i = np.arange(lo, min(n, lo + chunk))
            cell = key[i] + shift
            cnt = count[cell]
            tot = int(cnt.sum())
            if tot == 0:
                continue
            ii = np.repeat(i, cnt)
            first = np.repeat(start[cell] - (np.cumsum(cnt) - cnt), cnt)
            jj = order[first + np.arange(tot)]
            if (a, b, d) == (0, 0, 0):
                keep = jj > ii
                ii, jj = ii[keep], jj[keep]
            dx = x[ii] - x[jj]
            cut = radius[ii] + radius[jj] + skin
            keep = np.einsum("ij,ij->i", dx, dx) < cut * cut
            ii, jj = ii[keep], jj[keep]
            out.append(np.stack([np.minimum(ii, jj), np.maximum(ii, jj)], axis=1))
    return np.concatenate(out) if out else np.zeros((0, 2), dtype=np.int64)


def slab_owner(x, ranks):
    """The engine's slabs: bound k = the (min(N - 1, k N / R))-th smallest z; owner = the number of
    bounds at or below z (upper_bound)."""
    n = len(x)
    z = np.sort(x[:, 2])
    bounds = np.array([z[min(n - 1, k * n // ranks)] for k in range(1, ranks)])
    return np.searchsorted(bounds, x[:, 2], side="right").astype(np.int64)


def rcb_owner(x, ranks, axis_rule="longest"):
    """Count-balanced recursive coordinate bisection (module docstring)."""
    owner = np.zeros(len(x), dtype=np.int64)
    cycle = (2, 0, 1)

    def split(idx, r0, k, depth):
        if k == 1 or len(idx) == 0:
            owner[idx] = r0
            return
        if axis_rule == "longest":
            ext = x[idx].max(axis=0) - x[idx].min(axis=0)
            axis = int(np.argmax(ext))
        else:
            axis = cycle[depth % 3]
        k1 = k // 2
        m = (len(idx) * k1) // k
        part = np.argpartition(x[idx, axis], m) if 0 < m < len(idx) else np.arange(len(idx))
        split(idx[part[:m]], r0, k1, depth + 1)
        split(idx[part[m:]], r0 + k1, k - k1, depth + 1)

    split(np.arange(len(x)), 0, ranks, 0)
    return owner


def measure(pairs, owner, ranks):
    """Figures of one decomposition from the pair list (i < j) and the owners."""
    n = len(owner)
    own = np.bincount(owner, minlength=ranks)
    oi, oj = owner[pairs[:, 0]], owner[pairs[:, 1]]
    cross = oi != oj
    # the engine's rule: evaluator = owner of the smaller id (pairs[:, 0]); its ghost is j
    key = np.unique(oi[cross] * n + pairs[cross, 1])
    ghosts = np.bincount(key // n, minlength=ranks)
    # partners: the ranks a rank receives ghosts from (one message each way per step)
    src = np.unique((key // n) * ranks + owner[key % n])
    partners = np.bincount(src // ranks, minlength=ranks)
    both = np.unique(np.concatenate([oi[cross] * n + pairs[cross, 1],
                                     oj[cross] * n + pairs[cross, 0]]))
    ghosts2 = np.bincount(both // n, minlength=ranks)
    total = int(ghosts.sum())
    return {
        "ranks": ranks,
        "owned_max": int(own.max()),
        "owned_mean": n / ranks,
        "ghosts_total": total,
        "ghosts_max": int(ghosts.max()),
        "ghosts_mean": total / ranks,
        "ghost_fraction": total / n,
        "ghost_fraction_max_rank": float((ghosts / np.maximum(own, 1)).max()),
        "two_sided_ghosts_total": int(ghosts2.sum()),
        "two_sided_ghost_fraction": int(ghosts2.sum()) / n,
        "straddling_pairs": int(cross.sum()),
        "pairs": int(len(pairs)),
        "partners_max": int(partners.max()),
        "bytes_per_step": (B_FORWARD + B_REVERSE) * total,
        "bytes_per_step_max_rank": (B_FORWARD + B_REVERSE) * int(ghosts.max()),
    }


OWNERS = {
    "slabs": slab_owner,
    "rcb": lambda x, r: rcb_owner(x, r, "longest"),
    "rcb-cycle": lambda x, r: rcb_owner(x, r, "cycle"),
}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run", help="run file (HDF5)")
    p.add_argument("--frame", type=int, default=-1, help="frame index (default: the last)")
    p.add_argument("--ranks", default="2,3,4,8,16,32,64")
    p.add_argument("--schemes", default="slabs,rcb,rcb-cycle")
    p.add_argument("--skin", type=float, default=None,
                   help="m (default: 0.3 x the smallest species radius, the engine's)")
    p.add_argument("--json", default=None, help="write the figures to this JSON file")
    a = p.parse_args(argv)
    try:
        ranks = [int(r) for r in a.ranks.split(",")]
    except ValueError:
        fail(f"--ranks {a.ranks}: allowed a comma-separated list of integers >= 1")
    if not ranks or min(ranks) < 1:
        fail(f"--ranks {a.ranks}: allowed integers >= 1")
    schemes = a.schemes.split(",")
    for s in schemes:
        if s not in OWNERS:
            fail(f"--schemes: {s}: allowed {', '.join(OWNERS)}")
    t, x, radius, skin, name = load_frame(a.run, a.frame)
    if a.skin is not None:
        if not a.skin > 0:
            fail(f"--skin {a.skin}: allowed > 0")
        skin = a.skin
    pairs = neighbour_pairs(x, radius, skin)
    lo, hi = x.min(axis=0), x.max(axis=0)
    print(f"{name}: frame t = {t:.4g} s, N = {len(x):,}, skin {1e3 * skin:.3g} mm, "
          f"{len(pairs):,} listed pairs ({2 * len(pairs) / len(x):.2f} per particle), bed "
          f"extent x {hi[0] - lo[0]:.3f} y {hi[1] - lo[1]:.3f} z {hi[2] - lo[2]:.3f} m")
    print("| scheme | ranks | particles/rank max/mean | ghosts/rank max (mean) | ghost fraction "
          "(max rank) | two-sided | straddling pairs | partners max | kB/step all (max rank) |")
    print("|---|---|---|---|---|---|---|---|---|")
    rows = []
    for r in ranks:
        for s in schemes:
            m = measure(pairs, OWNERS[s](x, r), r)
            m["scheme"] = s
            rows.append(m)
            print(f"| {s} | {r} | {m['owned_max'] / m['owned_mean']:.3f} | "
                  f"{m['ghosts_max']:,} ({m['ghosts_mean']:,.0f}) | {m['ghost_fraction']:.4f} "
                  f"({m['ghost_fraction_max_rank']:.3f}) | {m['two_sided_ghost_fraction']:.4f} | "
                  f"{m['straddling_pairs']:,} | {m['partners_max']} | "
                  f"{m['bytes_per_step'] / 1e3:,.1f} ({m['bytes_per_step_max_rank'] / 1e3:,.1f}) |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"run": a.run, "scene": name, "time": t, "particles": len(x),
                       "skin": skin, "pairs": int(len(pairs)), "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
