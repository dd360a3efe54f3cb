#!/usr/bin/env python3
"""Writes a closed drum (cylinder shell + two end caps) as an ASCII STL for LIGGGHTS.

Drum axis +z from z = 0 to z = L through x = y = 0 (the drumbeat scene geometry), radius R.
The shell has `segments` facets around and `rings` along z; the caps are fans around the axis.
Normals point into the drum (LIGGGHTS does not use them for contact, but keeps them consistent).
The facet chord error is R (1 - cos(pi / segments)): 0.07 mm for R = 0.2 m and 120 segments,
2 % of the small particles' radius.

usage: make_drum_stl.py OUT.stl [--radius 0.2] [--length 0.4] [--segments 120] [--rings 8]
"""
import argparse
import math



def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def facet(out, a, b, c, inward):
    n = cross(sub(b, a), sub(c, a))
    norm = math.sqrt(sum(x * x for x in n))
    n = [x / norm for x in n]
    if sum(x * y for x, y in zip(n, inward)) < 0:  # flip to point into the drum
        b, c = c, b
        n = [-x for x in n]
    out.append(
        "facet normal {:.9e} {:.9e} {:.9e}\n outer loop\n".format(*n)
        + "".join("  vertex {:.9e} {:.9e} {:.9e}\n".format(*v) for v in (a, b, c))
        + " endloop\nendfacet\n"
    )


def main():
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("--radius", type=float, default=0.2)
    p.add_argument("--length", type=float, default=0.4)
    p.add_argument("--segments", type=int, default=120)
    p.add_argument("--rings", type=int, default=8)
    a = p.parse_args()
    R, L, n, m = a.radius, a.length, a.segments, a.rings
    phi = [2 * math.pi * k / n for k in range(n + 1)]
    zs = [L * j / m for j in range(m + 1)]
    out = []
    for k in range(n):
        c0, s0, c1, s1 = math.cos(phi[k]), math.sin(phi[k]), math.cos(phi[k + 1]), math.sin(phi[k + 1])
        mid = 0.5 * (phi[k] + phi[k + 1])
        inward = [-math.cos(mid), -math.sin(mid), 0.0]
        for j in range(m):
            p00 = [R * c0, R * s0, zs[j]]
            p10 = [R * c1, R * s1, zs[j]]
            p01 = [R * c0, R * s0, zs[j + 1]]
            p11 = [R * c1, R * s1, zs[j + 1]]
            facet(out, p00, p10, p11, inward)
            facet(out, p00, p11, p01, inward)
        for z, inward_z in ((0.0, 1.0), (L, -1.0)):
            centre = [0.0, 0.0, z]
            facet(out, centre, [R * c0, R * s0, z], [R * c1, R * s1, z],
                  [0.0, 0.0, inward_z])
    with open(a.out, "w") as f:
        f.write("solid drum\n" + "".join(out) + "endsolid drum\n")
    print(f"{a.out}: {len(out)} facets, R = {R} m, L = {L} m")


if __name__ == "__main__":
    main()
