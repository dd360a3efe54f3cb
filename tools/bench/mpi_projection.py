#!/usr/bin/env python3
"""Projection of drumbeat-sim's MPI strong and weak scaling from measured per-core rates.

Not a measurement: a model whose inputs are measured here (docs/PERFORMANCE.md, "MPI
scaling, projected") and whose assumptions are printed with its table. Per step and rank:

    t_step = n_own / r_core                       (the step's work on the rank's particles)
           + n_ghost * g / r_core                  (the ghosts' share of list builds and loops)
           + m * latency + n_ghost * B_ghost / bw  (forward positions, reverse forces)
           + t_rebuild / k                         (a rebuild every k steps: its collectives,
                                                    and at the share c of rebuilds that cut new
                                                    faces every particle's z onto every rank)

and memory per rank (one process: --process-bytes a particle): its list region's particles
(its slab and a halo of 2 r_max + skin on each side) at --memory-bytes each, plus --id-bytes for every particle of the run (kept by id on
every rank), plus on rank 0 --output-bytes for every particle (the output's state by id).

n_ghost: particles within the effective ghost width w_eff of a rank's faces, from the bed's
number density n = N / (A_bed L) and the faces' area (slabs: 2 faces of the bed's cross-section
A_bed = F pi D^2 / 4, capped at the neighbouring slabs' content; recursive bisection: the surface
of a cube of the rank's bed volume); or, with --ghosts FILE, the slowest rank's ghosts measured
on a frame of a run by tools/bench/decomposition_ghosts.py --json FILE (slabs and rcb). Usage:

    tools/bench/mpi_projection.py [--scene scenes/mill-1m.json] [--rate 16e6] [--ghosts G.json]
"""
import argparse
import json
import math
import sys


def bed(scene):
    d, length = scene["drum"]["diameter"], scene["drum"]["length"]
    comp = scene["composition"]
    fill, packing = comp["fill_fraction"], comp["packing_fraction"]
    diameters = [s["diameter"] for s in scene["species"]]
    ratio = [comp["volume_ratio"][s["name"]] for s in scene["species"]]
    solid = fill * math.pi * d * d / 4 * length * packing
    counts = [solid * r / sum(ratio) / (math.pi * dd**3 / 6) for dd, r in zip(diameters, ratio)]
    return d, length, fill, sum(counts), max(diameters), min(diameters)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scene", default="scenes/mill-1m.json")
    p.add_argument("--scale", type=float, default=1.0,
                   help="particles x this (weak scaling: the mill made longer)")
    p.add_argument("--rate", type=float, default=16e6,
                   help="particle-steps/s of one core on a settled bed (measured: one thread)")
    p.add_argument("--width-factor", type=float, default=0.35,
                   help="w_eff / (2 r_max + skin): the share of the full reach layer that a "
                        "settled bed's listed pairs reach (calibration below)")
    p.add_argument("--ghost-work", type=float, default=0.5,
                   help="g: a ghost's cost relative to an owned particle")
    p.add_argument("--latency", type=float, default=2e-6, help="s per message")
    p.add_argument("--bandwidth", type=float, default=12e9, help="B/s per rank")
    p.add_argument("--rebuild-every", type=float, default=50, help="k: steps per rebuild")
    p.add_argument("--state-bytes", type=float, default=8,
                   help="B per particle gathered onto every rank at a rebuild (its z; the work "
                        "weights travel only when the faces are cut anew)")
    p.add_argument("--cut-share", type=float, default=0.1,
                   help="c: the share of rebuilds that cut new faces and gather every z (the "
                        "others keep the faces and send the owner changes and the regions' "
                        "states alone; measured with the work balance's default tolerance: 4 "
                        "of 53 rebuilds on paper-F10-n40's turning bed, 1 of 89 on "
                        "paper-F20-n40's; 1 with the count balance or a tolerance of 0)")
    p.add_argument("--memory-bytes", type=float, default=830,
                   help="B per particle a rank's arrays hold during the steps (its own and its "
                        "list region's; measured on rank 1 of the 1 m mill on 2 ranks)")
    p.add_argument("--process-bytes", type=float, default=650,
                   help="B per particle of one process (no domain) during the steps (measured "
                        "on the 1 m mill)")
    p.add_argument("--id-bytes", type=float, default=29,
                   help="B per particle of the run every rank keeps by id (two owners, z, index, "
                        "the ghost exchange's owner and index; 45 where the faces are cut anew "
                        "at every rebuild and the z and weights' buffers stay)")
    p.add_argument("--output-bytes", type=float, default=72,
                   help="B per particle of the run rank 0 adds for its output (x, v, w by id)")
    p.add_argument("--ranks", default="1,2,4,8,16,32,64")
    p.add_argument("--ghosts", default=None,
                   help="JSON of tools/bench/decomposition_ghosts.py --json: the slowest rank's "
                        "measured ghosts (slabs, rcb) instead of the model's, where it has the "
                        "rank count")
    p.add_argument("--weak", action="store_true",
                   help="weak scaling: the scene's particles per rank, the mill made longer "
                        "with the rank count (efficiency against one rank of the same size)")
    a = p.parse_args()
    with open(a.scene) as f:
        scene = json.load(f)
    d, length, fill, n0, d_max, d_min = bed(scene)
    measured = {}
    if a.ghosts:
        if a.weak or a.scale != 1.0:
            print("mpi_projection: error: --ghosts: counts measured on one bed; not with "
                  "--weak or --scale", file=sys.stderr)
            sys.exit(2)
        try:
            with open(a.ghosts) as f:
                g = json.load(f)
            measured = {(row["scheme"], row["ranks"]): row["ghosts_max"] for row in g["rows"]}
        except (OSError, ValueError, KeyError) as e:
            print(f"mpi_projection: error: --ghosts {a.ghosts}: {e}", file=sys.stderr)
            sys.exit(2)
        print(f"ghosts measured: the slowest rank's, {g['scene']} at t = {g['time']:.3g} s, "
              f"N = {g['particles']:,} (where the table has them: slabs, rcb)")
    skin = 0.3 * d_min / 2
    w_eff = a.width_factor * (d_max + skin)
    halo = d_max + skin  # a rank's list region: its slab and 2 r_max + skin on each side
    area = fill * math.pi * d * d / 4
    print(f"scene {scene['name']}: D = {d} m, L = {length} m, F = {fill}, N = {n0:,.0f} x "
          f"{a.scale}; w_eff = {a.width_factor} x {1e3 * (d_max + skin):.1f} mm = "
          f"{1e3 * w_eff:.2f} mm; core {a.rate / 1e6:g} M particle-steps/s; network "
          f"{1e6 * a.latency:g} us, {a.bandwidth / 1e9:g} GB/s; rebuild every "
          f"{a.rebuild_every:g} steps, {a.cut_share:g} of them new faces")
    print("| ranks | particles/rank | ghosts/rank slabs (fraction) | ghosts/rank bisection | "
          "step ms slabs, ghosts only | + replicated gather | efficiency slabs, ghosts only "
          "| + gather | efficiency bisection | memory/rank (rank 0) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in (int(x) for x in a.ranks.split(",")):
        grow = a.scale * (r if a.weak else 1)
        n = n0 * grow
        t1 = n / a.rate
        length_r = length * grow
        density = n / (area * length_r)
        own = n / r
        if r == 1:
            slab = cube = 0.0
        else:
            slab_thickness = length_r / r
            per_face = density * area * min(w_eff, slab_thickness)
            slab = 2 * per_face if r > 2 else per_face
            volume = area * length_r / r
            # bisection cuts the longest side first: as slabs until its boxes are cubes
            cube = min(slab, density * 6 * volume ** (2 / 3) * w_eff)
        slab = measured.get(("slabs", r), slab)
        cube = measured.get(("rcb", r), cube)
        def step(ghosts, gather):
            t = (own + a.ghost_work * ghosts) / a.rate
            if r > 1:
                t += 4 * a.latency + ghosts * 120 / a.bandwidth
                if gather:
                    t += (a.cut_share * n * a.state_bytes / a.bandwidth +
                          r * a.latency) / a.rebuild_every
            return t
        ts, tg, tb = step(slab, False), step(slab, True), step(cube, False)
        faces = 0 if r == 1 else 1 if r == 2 else 2
        region = min(n, own + faces * density * area * halo)
        if r == 1:
            mem = n * a.process_bytes / 2**30
        else:
            mem = (region * a.memory_bytes + n * a.id_bytes) / 2**30
        mem0 = mem + (n * a.output_bytes / 2**30 if r > 1 else 0)
        print(f"| {r} | {own:,.0f} | {slab:,.0f} ({slab / own:.3f}) | {cube:,.0f} | "
              f"{1e3 * ts:.3g} | {1e3 * tg:.3g} | {t1 / (r * ts):.2f} | {t1 / (r * tg):.2f} | "
              f"{t1 / (r * tb):.2f} | {mem:.2f} GiB ({mem0:.2f}) |")


if __name__ == "__main__":
    main()
