#!/usr/bin/python3
"""run_study.py — the speed/accuracy study (docs/STUDY.md).

Runs drumbeat-sim on scenes/study-small.json (937 particles) for every setting of the study
(shear-modulus scale, time-step fraction, segment interval, seed), analyses each run with
drumbeat-analyze (rrte grid 10, si, repose, all in the window [0.5, 1.5) s), runs the binary
impact of tests/scenes/two-sphere-impact.json at each modulus and step fraction, and writes
every raw figure to OUT/cases.json. Errors against the reference are computed by
tools/study/report_study.py, which also draws the charts.

    /usr/bin/python3 tools/study/run_study.py [--out runs/study] [--only NAME ...] [--list]

A case whose run file and analyses already exist is not run again (delete its folder to
redo it). Each case records the wall time of drumbeat-sim (the whole process: fill, settle,
rotate, write), the exit code, and the simulation's own summary lines. Cases that the
stability guard stops (exit 3) are kept: they are results of the study.
"""
import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(os.environ.get("BUILD_DIR", os.path.join(ROOT, "build")), "bin")
SCENE = os.path.join(ROOT, "scenes", "study-small.json")
IMPACT = os.path.join(ROOT, "tests", "scenes", "two-sphere-impact.json")
WINDOW = "0.5:1.5"

# name -> overrides of the study scene. "ref" is the reference: the true modulus.
DRUM_CASES = {
    "ref-G22e9-f0.25": {"stiffness.shear_modulus": 22e9},
    # The reference's own step error: the same at 10 % of Rayleigh.
    "G22e9-f0.1": {"stiffness.shear_modulus": 22e9, "time.step_fraction": 0.1},
    # The modulus scale at the default step fraction.
    "G1e7-f0.25": {"stiffness.shear_modulus": 1e7},
    "G1e8-f0.25": {"stiffness.shear_modulus": 1e8},
    "G3e8-f0.25": {"stiffness.shear_modulus": 3e8},
    "G1e9-f0.25": {"stiffness.shear_modulus": 1e9},
    # G = 1e8 is at the edge of the 5 % overlap guard in this drum (the wall overlap reaches 5 %
    # on some trajectories): its step-fraction run at 0.05 tripped it, so the step fraction,
    # segment interval and seed sweeps are at 3e8, the demo scene's modulus.
    "G1e8-f0.05": {"stiffness.shear_modulus": 1e8, "time.step_fraction": 0.05},
    "G3e8-f0.05": {"stiffness.shear_modulus": 3e8, "time.step_fraction": 0.05},
    "G3e8-f0.1": {"stiffness.shear_modulus": 3e8, "time.step_fraction": 0.1},
    "G3e8-f0.4": {"stiffness.shear_modulus": 3e8, "time.step_fraction": 0.4},
    "G3e8-f0.5": {"stiffness.shear_modulus": 3e8, "time.step_fraction": 0.5},
    "G3e8-f0.75": {"stiffness.shear_modulus": 3e8, "time.step_fraction": 0.75},
    "G3e8-f1.0": {"stiffness.shear_modulus": 3e8, "time.step_fraction": 1.0},
    "G3e8-f0.25-seg0.001": {"stiffness.shear_modulus": 3e8, "output.segment_interval": 0.001},
    "G3e8-f0.25-seg0.1": {"stiffness.shear_modulus": 3e8, "output.segment_interval": 0.1},
    # The noise floor: the same setting from other random fills.
    "G3e8-f0.25-seed2": {"stiffness.shear_modulus": 3e8, "seed": 2},
    "G3e8-f0.25-seed3": {"stiffness.shear_modulus": 3e8, "seed": 3},
    # Is the 1e8 repose offset more than the spread? The same from another fill.
    "G1e8-f0.25-seed2": {"stiffness.shear_modulus": 1e8, "seed": 2},
}

# The binary impact (e = 0.727, 1 m/s head on) at every modulus and step fraction.
IMPACT_CASES = {}
for _label, _g in (("1e7", 1e7), ("1e8", 1e8), ("1e9", 1e9), ("22e9", 22e9)):
    for _f in (0.05, 0.1, 0.25, 0.5):
        IMPACT_CASES[f"impact-G{_label}-f{_f}"] = {
            "stiffness": {"shear_modulus": _g, "material": "glass"},
            "time.step_fraction": _f, "time.duration": 0.004}


def sets(overrides):
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={json.dumps(v) if not isinstance(v, str) else v}"]
    return out


def summary_lines(text):
    keep = {}
    for line in text.splitlines():
        for key in ("particles", "simulated", "wall time", "events", "closure"):
            if line.startswith(key):
                keep[key] = line[len(key):].strip()
    return keep


def run_sim(scene, overrides, folder):
    run = os.path.join(folder, "run.h5")
    cmd = [os.path.join(BIN, "drumbeat-sim"), scene, "--out", run] + sets(overrides)
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    with open(os.path.join(folder, "sim.log"), "w") as f:
        f.write(" ".join(cmd) + "\n" + p.stdout + p.stderr)
    errors = [l for l in p.stderr.splitlines() if "error" in l]
    return {"command": " ".join(os.path.relpath(c, ROOT) if c.startswith(ROOT) else c for c in cmd),
            "rc": p.returncode, "wall_s": wall, "summary": summary_lines(p.stdout),
            "error": errors[-1] if errors else None}


def analyse(folder, what, args):
    out = os.path.join(folder, f"{what}.json")
    cmd = [os.path.join(BIN, "drumbeat-analyze"), what, os.path.join(folder, "run.h5")] + args + [
        "--out", out]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"rc": p.returncode, "error": p.stderr.strip()}
    return {"rc": 0, "wall_s": time.monotonic() - t0, "file": os.path.basename(out)}


def case_folder(name, out_dir):
    """The case's folder (created), its case.json path, and the case already there or None."""
    folder = os.path.join(out_dir, name)
    os.makedirs(folder, exist_ok=True)
    meta_path = os.path.join(folder, "case.json")
    done = json.load(open(meta_path)) if os.path.exists(meta_path) else None
    return folder, meta_path, done


def drum_case(name, overrides, out_dir):
    folder, meta_path, done = case_folder(name, out_dir)
    if done:
        return done
    print(f"run_study: {name}: drumbeat-sim {' '.join(sets(overrides))}", flush=True)
    case = {"name": name, "kind": "drum", "overrides": overrides, "sim": run_sim(SCENE, overrides, folder)}
    if case["sim"]["rc"] == 0:
        case["rrte"] = analyse(folder, "rrte", ["--grid", "10", "--window", WINDOW])
        case["si"] = analyse(folder, "si", ["--grid", "10", "--window", WINDOW])
        case["repose"] = analyse(folder, "repose", ["--window", WINDOW])
        # Monte Carlo estimates of the window's abrasive-media energy at several sample counts.
        case["mc"] = {}
        for k in (100, 1000, 10000, 100000):
            case["mc"][str(k)] = analyse(folder, "spectrum", [
                "--window", WINDOW, "--estimator", "mc", "--samples", str(k), "--seed", "1"])
            if case["mc"][str(k)]["rc"] == 0:
                os.replace(os.path.join(folder, "spectrum.json"), os.path.join(folder, f"mc-{k}.json"))
                case["mc"][str(k)]["file"] = f"mc-{k}.json"
    json.dump(case, open(meta_path, "w"), indent=1)
    print(f"run_study: {name}: rc {case['sim']['rc']}, {case['sim']['wall_s']:.1f} s"
          + (f" ({case['sim']['error']})" if case["sim"]["error"] else ""), flush=True)
    return case


def impact_case(name, overrides, out_dir):
    folder, meta_path, done = case_folder(name, out_dir)
    if done:
        return done
    case = {"name": name, "kind": "impact", "overrides": overrides, "sim": run_sim(IMPACT, overrides, folder)}
    if case["sim"]["rc"] == 0:
        import h5py
        with h5py.File(os.path.join(folder, "run.h5"), "r") as f:
            case["event_energy_J"] = float(f["/events/energy"][...].astype("f8").sum())
            case["events"] = int(f["/events/energy"].shape[0])
    json.dump(case, open(meta_path, "w"), indent=1)
    return case


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "study"))
    ap.add_argument("--only", nargs="*", help="case names to run (default all)")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    args = ap.parse_args()
    if args.list:
        for n, o in list(DRUM_CASES.items()) + list(IMPACT_CASES.items()):
            print(n, o)
        return 0
    for exe in ("drumbeat-sim", "drumbeat-analyze"):
        if not os.access(os.path.join(BIN, exe), os.X_OK):
            print(f"run_study: {os.path.join(BIN, exe)} is missing: build first (tools/test)", file=sys.stderr)
            return 2
    os.makedirs(args.out, exist_ok=True)
    cases = []
    for n, o in IMPACT_CASES.items():
        if not args.only or n in args.only:
            cases.append(impact_case(n, o, args.out))
    for n, o in DRUM_CASES.items():
        if not args.only or n in args.only:
            cases.append(drum_case(n, o, args.out))
    json.dump(cases, open(os.path.join(args.out, "cases.json"), "w"), indent=1)
    print(f"run_study: {len(cases)} cases in {args.out}/cases.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
