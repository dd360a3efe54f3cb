#!/usr/bin/python3
"""window_floor.py — does a longer window lift the study's map errors out of the noise floor?

docs/STUDY.md found every setting's RRTE-map error at the seed-to-seed spread for a 1 s window.
This runs the study drum (scenes/study-small.json) for DURATION s at the default modulus
(3e8 Pa, 25 % of the Rayleigh time) from three random fills, at 1e9 Pa, at 3e8 Pa with half the
Rayleigh time as step, and at the true 22 GPa (the reference, 25 %), then for windows [0.5, 0.5 + W) of W = 1, 2, 4 s compares on grid 10:

  * floor(W): relative L2 of the radial and axial RRTE maps and |Δ total RRTE|/total between the
    three 3e8 fills (the three pairs; mean and largest);
  * error(W): the same between each setting (seed 1) and the 22 GPa reference (seed 1).

If the floor falls roughly as 1/√W and an error does not, the setting's bias shows at the window
where it crosses the floor. Writes OUT/window_floor.json, OUT/window_floor.md and
OUT/window_floor.png.

    /usr/bin/python3 tools/study/window_floor.py [--runs runs/study-window] [--out docs/study]

A run whose file exists is not run again (delete its folder to redo it); each run's wall time
and summary are kept in its folder (sim.json).
"""
import argparse
import itertools
import json
import math
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_study import rel_l2  # noqa: E402  (the same error measure as the study)
from run_study import BIN, ROOT, SCENE, sets, summary_lines  # noqa: E402

DURATION = 4.5
WINDOWS = (1.0, 2.0, 4.0)
START = 0.5
RUNS = {
    "G3e8-seed1": {"stiffness.shear_modulus": 3e8},
    "G3e8-seed2": {"stiffness.shear_modulus": 3e8, "seed": 2},
    "G3e8-seed3": {"stiffness.shear_modulus": 3e8, "seed": 3},
    "G1e9-seed1": {"stiffness.shear_modulus": 1e9},
    "G3e8-f0.5-seed1": {"stiffness.shear_modulus": 3e8, "time.step_fraction": 0.5},
    "G22e9-seed1": {"stiffness.shear_modulus": 22e9},
}
REFERENCE = "G22e9-seed1"
FILLS = ("G3e8-seed1", "G3e8-seed2", "G3e8-seed3")
# Compared with the reference (1e8 trips the overlap guard in this drum, docs/STUDY.md).
SETTINGS = ("G3e8-seed1", "G1e9-seed1", "G3e8-f0.5-seed1")


def run(name, overrides, runs_dir):
    folder = os.path.join(runs_dir, name)
    os.makedirs(folder, exist_ok=True)
    h5 = os.path.join(folder, "run.h5")
    meta = os.path.join(folder, "sim.json")
    if os.path.exists(h5) and os.path.exists(meta):
        return json.load(open(meta))
    cmd = [os.path.join(BIN, "drumbeat-sim"), SCENE, "--out", h5, "--duration", str(DURATION),
           "--threads", "1"] + sets(overrides)
    print(f"window_floor: {name}: {' '.join(cmd[1:])}", flush=True)
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    out = {"command": " ".join(os.path.relpath(c, ROOT) if c.startswith(ROOT) else c for c in cmd),
           "rc": p.returncode, "wall_s": time.monotonic() - t0,
           "summary": summary_lines(p.stdout)}
    if p.returncode != 0:
        sys.exit(f"window_floor: {name} failed (rc {p.returncode}): {p.stderr.strip()[-400:]}")
    json.dump(out, open(meta, "w"), indent=1)
    print(f"window_floor: {name}: {out['wall_s']:.0f} s", flush=True)
    return out


def rrte(name, window, runs_dir):
    folder = os.path.join(runs_dir, name)
    out = os.path.join(folder, f"rrte-{window:g}.json")
    if not os.path.exists(out):
        w = f"{START}:{START + window}"
        cmd = [os.path.join(BIN, "drumbeat-analyze"), "rrte", os.path.join(folder, "run.h5"),
               "--grid", "10", "--window", w, "--out", out]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"window_floor: {' '.join(cmd)} failed: {p.stderr.strip()}")
    return json.load(open(out))


def differences(a, r):
    total = abs(a["total_rrte"] - r["total_rrte"]) / r["total_rrte"]
    return {"radial": rel_l2(a["radial"], r["radial"]), "axial": rel_l2(a["axial"], r["axial"]),
            "total": total}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default=os.path.join(ROOT, "runs", "study-window"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "study"))
    args = ap.parse_args()
    sims = {n: run(n, o, args.runs) for n, o in RUNS.items()}
    result = {"duration_s": DURATION, "start_s": START, "grid": 10, "runs": sims, "windows": {}}
    for w in WINDOWS:
        maps = {n: rrte(n, w, args.runs) for n in RUNS}
        pairs = [differences(maps[a], maps[b]) for a, b in itertools.combinations(FILLS, 2)]
        floor = {k: {"mean": sum(p[k] for p in pairs) / len(pairs), "max": max(p[k] for p in pairs)}
                 for k in ("radial", "axial", "total")}
        errors = {n: differences(maps[n], maps[REFERENCE]) for n in SETTINGS}
        result["windows"][f"{w:g}"] = {"floor": floor, "error": errors,
                                       "total_rrte": {n: maps[n]["total_rrte"] for n in RUNS}}
    os.makedirs(args.out, exist_ok=True)
    json.dump(result, open(os.path.join(args.out, "window_floor.json"), "w"), indent=1)
    lines = ["| window (s) | floor radial (mean / max) | floor axial | floor total RRTE | " +
             " | ".join(f"{n} vs 22 GPa radial / axial / total" for n in SETTINGS) + " |",
             "|---|---|---|---|" + "---|" * len(SETTINGS)]
    for w, r in result["windows"].items():
        f, e = r["floor"], r["error"]
        err = lambda n: " / ".join(f"{e[n][k]:.3f}" for k in ("radial", "axial", "total"))
        lines.append(f"| {w} | {f['radial']['mean']:.3f} / {f['radial']['max']:.3f} | "
                     f"{f['axial']['mean']:.3f} / {f['axial']['max']:.3f} | "
                     f"{f['total']['mean']:.3f} / {f['total']['max']:.3f} | " +
                     " | ".join(err(n) for n in SETTINGS) + " |")
    open(os.path.join(args.out, "window_floor.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(result, os.path.join(args.out, "window_floor.png"))
    return 0


def plot(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ws = [float(w) for w in result["windows"]]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for ax, key, title in zip(axes, ("radial", "axial", "total"),
                              ("radial RRTE map", "axial RRTE map", "total RRTE")):
        rows = [result["windows"][f"{w:g}"] for w in ws]
        ax.plot(ws, [r["floor"][key]["mean"] for r in rows], "k--o", label="fill to fill (3e8)")
        for n, style in zip(SETTINGS, ("b-o", "g-s", "r-^")):
            ax.plot(ws, [r["error"][n][key] for r in rows], style, label=f"{n} vs 22 GPa")
        f1 = rows[0]["floor"][key]["mean"]
        ax.plot(ws, [f1 / math.sqrt(w / ws[0]) for w in ws], color="grey", lw=0.8, label="1/√W")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("window W (s)")
        ax.set_title(title)
    axes[0].set_ylabel("relative difference")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    sys.exit(main())
