#!/usr/bin/python3
"""report_study.py — errors, charts and tables of the speed/accuracy study (docs/STUDY.md).

Reads every STUDY/*/case.json written by tools/study/run_study.py and the analyses next to
them, computes each case's error against the reference case (true modulus, 25 % of Rayleigh)
on the same grid (10) and window ([0.5, 1.5) s), and writes into OUT:

    summary.json       every figure below, per case
    study.md           the tables (included in docs/STUDY.md)
    tradeoff.png       cost against the error of each quantity, Pareto front marked
    impact.png         restitution error of the binary impact against steps per contact
    montecarlo.png     Monte Carlo estimator: samples against relative error and time

    /usr/bin/python3 tools/study/report_study.py [--study runs/study] [--out docs/study]

Errors: radial and axial RRTE maps — relative L2, sqrt(Σ(a−r)²/Σr²) over the cells defined in
both; total RRTE — |a − r|/r; SI(t) — root-mean-square difference over the frames of the window
(matched by time); dynamic angle of repose — |mean(a) − mean(r)| of the centroid estimator over
the window's frames, degrees; restitution — e measured from the event energy of the binary impact,
e = sqrt(1 − E/(½ μ v²)), against the scene's 0.727. Cost: particle-steps of the rotation
(exact: particles × steps, from the run's summary) and the measured wall time of drumbeat-sim.
"""
import argparse
import glob
import json
import math
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REFERENCE = "ref-G22e9-f0.25"
BASE = "G3e8-f0.25"  # the chosen default, and the base of the segment-interval comparison
E_TARGET = 0.727
# The binary impact: two 6 mm glass spheres (2500 kg/m³) approaching at 1 m/s.
MASS = 2500.0 * math.pi / 6.0 * 0.006 ** 3
E_IN = 0.5 * (0.5 * MASS) * 1.0 ** 2


def fail(msg):
    print(f"report_study: error: {msg}", file=sys.stderr)
    sys.exit(2)


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")


def flat(rows):
    return [v for row in rows for v in row]


def rel_l2(a, r):
    num = den = 0.0
    n = 0
    for x, y in zip(flat(a), flat(r)):
        if x is None or y is None:
            continue
        num += (x - y) ** 2
        den += y * y
        n += 1
    return math.sqrt(num / den) if den > 0 else None


def si_rms(a, r):
    ra = {round(f["time"], 6): f["si"] for f in r["frames"] if f["si"] is not None}
    d = [(f["si"] - ra[round(f["time"], 6)]) ** 2 for f in a["frames"]
         if f["si"] is not None and round(f["time"], 6) in ra]
    return math.sqrt(sum(d) / len(d)) if d else None


def number(text, pattern):
    m = re.search(pattern, text or "")
    return float(m.group(1)) if m else None


def drum_figures(folder, case):
    sim = case["sim"]
    out = {"name": case["name"], "overrides": case["overrides"], "rc": sim["rc"],
           "wall_s": sim["wall_s"], "error": sim.get("error")}
    s = sim.get("summary", {})
    steps = number(s.get("simulated"), r"in (\d+) steps")
    particles = number(s.get("particles"), r"^(\d+)")
    out["dt_us"] = number(s.get("simulated"), r"steps of ([0-9.]+)")
    if out["dt_us"] is not None and re.search(r"steps of [0-9.]+ ns", s.get("simulated", "")):
        out["dt_us"] *= 1e-3
    out["rotation_wall_s"] = number(s.get("wall time"), r"^([0-9.]+) s")
    out["particle_steps"] = steps * particles if steps and particles else None
    out["events"] = number(s.get("events"), r"^(\d+)")
    out["closure_pct"] = number(s.get("closure"), r"= ([-0-9.e]+) %")
    if sim["rc"] != 0:
        out["stopped_at_s"] = number(out["error"], r"at t = ([0-9.e-]+) s")
        return out, None
    data = {k: load(os.path.join(folder, f"{k}.json")) for k in ("rrte", "si", "repose")}
    out["total_rrte"] = data["rrte"]["total_rrte"]
    out["repose_deg"] = data["repose"]["centroid_deg"]["mean"]
    out["repose_surface_deg"] = data["repose"]["surface_deg"]["mean"]
    sis = [f["si"] for f in data["si"]["frames"] if f["si"] is not None]
    out["si_mean"] = sum(sis) / len(sis) if sis else None
    out["mc"] = {}
    for k, v in case.get("mc", {}).items():
        if v.get("rc") == 0:
            mc = load(os.path.join(folder, v["file"]))["monte_carlo"]
            out["mc"][k] = {"estimate": mc["estimate"], "exact": mc["exact"],
                            "standard_error": mc["standard_error"], "wall_s": v["wall_s"]}
    return out, data


def compare(fig, data, ref):
    fig["err_radial"] = rel_l2(data["rrte"]["radial"], ref["rrte"]["radial"])
    fig["err_axial"] = rel_l2(data["rrte"]["axial"], ref["rrte"]["axial"])
    a, r = data["rrte"]["total_rrte"], ref["rrte"]["total_rrte"]
    fig["err_total_rrte"] = abs(a - r) / r if a is not None and r else None
    fig["err_si_rms"] = si_rms(data["si"], ref["si"])
    a, r = data["repose"]["centroid_deg"]["mean"], ref["repose"]["centroid_deg"]["mean"]
    fig["err_repose_deg"] = abs(a - r) if a is not None and r is not None else None


def pareto(points):
    """Indices of the non-dominated (cost, error) points, both minimised."""
    keep = []
    for i, (c, e) in enumerate(points):
        if not any((c2 <= c and e2 <= e) and (c2 < c or e2 < e) for j, (c2, e2) in enumerate(points) if j != i):
            keep.append(i)
    return keep


def fmt(v, spec):
    return "—" if v is None else format(v, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default=os.path.join(ROOT, "runs", "study"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "study"))
    args = ap.parse_args()
    paths = sorted(glob.glob(os.path.join(args.study, "*", "case.json")))
    if not paths:
        fail(f"no case.json under {args.study}: run tools/study/run_study.py first")
    cases = {c["name"]: (os.path.dirname(p), c) for p in paths for c in [load(p)]}
    if REFERENCE not in cases or cases[REFERENCE][1]["sim"]["rc"] != 0:
        fail(f"the reference case {REFERENCE} is missing or failed in {args.study}")
    ref_fig, ref = drum_figures(*cases[REFERENCE])
    drums, impacts = [], []
    loaded = {}
    for name, (folder, case) in cases.items():
        if case["kind"] == "impact":
            f = {"name": name, "rc": case["sim"]["rc"], "G": case["overrides"]["stiffness"]["shear_modulus"],
                 "step_fraction": case["overrides"]["time.step_fraction"], "wall_s": case["sim"]["wall_s"]}
            if case["sim"]["rc"] == 0 and case.get("events") == 1:
                e = math.sqrt(max(0.0, 1.0 - case["event_energy_J"] / E_IN))
                f["restitution"] = e
                f["err_restitution"] = abs(e - E_TARGET) / E_TARGET
            impacts.append(f)
            continue
        fig, data = drum_figures(folder, case)
        if data is not None and name != REFERENCE:
            compare(fig, data, ref)
        drums.append(fig)
        loaded[name] = data
    drums.sort(key=lambda f: (f["particle_steps"] or 0))
    # The segment interval does not change the trajectory: compare those runs with the same run
    # at the default interval (same seed, modulus and step), not with the reference.
    base = loaded.get(BASE)
    for f in drums:
        if "-seg" in f["name"] and base is not None and loaded.get(f["name"]) is not None:
            d = {}
            compare(d, loaded[f["name"]], base)
            f["vs_base"] = d
    os.makedirs(args.out, exist_ok=True)
    summary = {"reference": ref_fig, "drum": drums, "impact": impacts}
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    write_tables(drums, impacts, ref_fig, os.path.join(args.out, "study.md"))
    plot(drums, impacts, args.out)
    print(f"report_study: {len(drums)} drum and {len(impacts)} impact cases -> {args.out}")
    return 0


def write_tables(drums, impacts, ref, path):
    lines = ["| case | dt (µs) | particle-steps | wall (s) | events | ledger closure (%) | radial L2 | axial L2 | "
             "total RRTE | SI rms | repose (°) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for d in drums:
        if d["rc"] != 0:
            lines.append(f"| {d['name']} | {fmt(d['dt_us'], '.3g')} | — | {d['wall_s']:.0f} | — | stopped (exit {d['rc']}) at t = "
                         f"{fmt(d.get('stopped_at_s'), '.3g')} s | | | | | |")
            continue
        lines.append(
            f"| {d['name']} | {fmt(d['dt_us'], '.3g')} | {fmt(d['particle_steps'], '.3g')} | {d['wall_s']:.0f} | {fmt(d['events'], '.3g')} | "
            f"{fmt(d.get('closure_pct'), '.3g')} | {fmt(d.get('err_radial'), '.3f')} | {fmt(d.get('err_axial'), '.3f')} | {fmt(d.get('err_total_rrte'), '.3f')} | "
            f"{fmt(d.get('err_si_rms'), '.3f')} | {fmt(d.get('err_repose_deg'), '.2f')} |")
    lines += ["", f"Reference {ref['name']}: total RRTE {fmt(ref.get('total_rrte'), '.4g')} W per particle, dynamic angle "
              f"of repose {fmt(ref.get('repose_deg'), '.1f')}° (centroid) / {fmt(ref.get('repose_surface_deg'), '.1f')}° "
              f"(surface fit), mean SI {fmt(ref.get('si_mean'), '.3f')}.", "",
              "| impact: G (Pa) | step fraction | restitution (target 0.727) | relative error |", "|---|---|---|---|"]
    for i in sorted(impacts, key=lambda x: (x["G"], x["step_fraction"])):
        lines.append(f"| {i['G']:.3g} | {i['step_fraction']} | {fmt(i.get('restitution'), '.4f')} | "
                     f"{fmt(i.get('err_restitution'), '.2%')} |")
    seg = [d for d in drums if "vs_base" in d]
    if seg:
        lines += ["", f"| segment interval case | events | against {BASE} (same trajectory): radial L2 | axial L2 | "
                  "total RRTE |", "|---|---|---|---|---|"]
        for d in seg:
            v = d["vs_base"]
            lines.append(f"| {d['name']} | {fmt(d['events'], '.3g')} | {fmt(v.get('err_radial'), '.2e')} | "
                         f"{fmt(v.get('err_axial'), '.2e')} | {fmt(v.get('err_total_rrte'), '.2e')} |")
    mc_rows = [(d["name"], k, v) for d in drums for k, v in sorted(d.get("mc", {}).items(), key=lambda kv: int(kv[0]))
               if d["name"] == BASE]
    if mc_rows:
        lines += ["", "| Monte Carlo samples per region | estimate / exact − 1 | standard error / exact | wall (s) |",
                  "|---|---|---|---|"]
        for _, k, v in mc_rows:
            lines.append(f"| {k} | {v['estimate'] / v['exact'] - 1:+.4f} | {v['standard_error'] / v['exact']:.4f} | {v['wall_s']:.2f} |")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def plot(drums, impacts, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [d for d in drums if d["rc"] == 0 and d.get("err_radial") is not None]
    metrics = [("err_radial", "radial RRTE map, relative L2"), ("err_axial", "axial RRTE map, relative L2"),
               ("err_total_rrte", "total RRTE, relative error"), ("err_si_rms", "SI(t), rms difference"),
               ("err_repose_deg", "angle of repose, |difference| (°)")]
    noise = [d for d in ok if d["name"].startswith(BASE + "-seed")]
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.2 * len(metrics), 4.2))
    for ax, (key, label) in zip(axes, metrics):
        pts = [(d["particle_steps"], d[key], d["name"]) for d in ok if d.get(key) is not None and "seed" not in d["name"]]
        if not pts:
            continue
        front = set(pareto([(c, e) for c, e, _ in pts]))
        for i, (c, e, n) in enumerate(pts):
            ax.scatter(c, e, color="C3" if i in front else "C0", zorder=3)
            ax.annotate(n.replace("-f", "\nf"), (c, e), fontsize=6, xytext=(3, 3), textcoords="offset points")
        fr = sorted((pts[i][0], pts[i][1]) for i in front)
        ax.plot([p[0] for p in fr], [p[1] for p in fr], color="C3", lw=1, label="Pareto front")
        nz = [d[key] for d in noise if d.get(key) is not None]
        if nz:
            ax.axhline(max(nz), color="grey", ls="--", lw=1, label="seed-to-seed spread")
        ax.set_xscale("log")
        ax.set_xlabel("cost: particle-steps for 1.5 s")
        ax.set_ylabel(label)
        ax.legend(fontsize=7)
    fig.suptitle("study-small (937 particles, grid 10, window [0.5, 1.5) s): error against the 22 GPa reference")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tradeoff.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.2))
    for g in sorted({i["G"] for i in impacts}):
        pts = sorted((i["step_fraction"], 100 * i["err_restitution"]) for i in impacts if i["G"] == g and "err_restitution" in i)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=f"G = {g:.3g} Pa")
    ax.axhline(1.0, color="grey", ls="--", lw=1, label="1 % tolerance")
    ax.set_xlabel("time step / Rayleigh time")
    ax.set_ylabel("restitution error (%)")
    ax.set_title("binary impact, 6 mm glass, e = 0.727, 1 m/s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "impact.png"), dpi=110)
    plt.close(fig)

    base = next((d for d in drums if d["name"] == BASE and d.get("mc")), None)
    if base:
        ks = sorted(base["mc"], key=int)
        fig, ax = plt.subplots(figsize=(6, 4.2))
        ax.loglog([int(k) for k in ks], [abs(base["mc"][k]["estimate"] / base["mc"][k]["exact"] - 1) for k in ks],
                  marker="o", label="|estimate / exact − 1|")
        ax.loglog([int(k) for k in ks], [base["mc"][k]["standard_error"] / base["mc"][k]["exact"] for k in ks],
                  marker="s", label="reported standard error / exact")
        ax2 = ax.twinx()
        ax2.semilogx([int(k) for k in ks], [base["mc"][k]["wall_s"] for k in ks], color="C2", marker="^", label="wall time")
        ax2.set_ylabel("wall time of the analysis (s)")
        ax.set_xlabel("Monte Carlo samples per region")
        ax.set_ylabel("relative error")
        ax.set_title("Monte Carlo estimate of the window's abrasive-media energy")
        ax.legend(fontsize=8, loc="lower left")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "montecarlo.png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
