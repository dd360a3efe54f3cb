#!/usr/bin/python3
"""Write RUNDIR/report.md for a run folder made by tools/run: the key figures (particles,
simulated time, wall time and particle-steps/s from the simulation summary, events, ledger
closure, total RRTE, final SI) and every PNG under RUNDIR/plots, embedded with a relative link.

Usage: report.py RUNDIR [--elapsed SECONDS]
Exit 2 when RUNDIR or its info.json is missing or wrong.
"""
import argparse
import json
import os
import re
import sys

PROG = os.path.basename(sys.argv[0])

# Captions of the plots tools/run makes (docs/USER_GUIDE.md explains them); others get their name.
CAPTIONS = {
    "rrte-map": "RRTE heat maps: radial section (left, drum outline) and axial section (right); grey = undefined cell",
    "si": "Segregation index SI(t) per frame (1 = segregated, 0 = mixed)",
    "profile": "Axial media-fraction profile over time",
    "spectrum": "Collision-energy spectra per pair type",
    "ledger": "Energy ledger: drive power against dissipation rate",
    "rrte-vs-si": "Total RRTE of sliding windows against SI",
}


def fail(msg):
    print(f"{PROG}: error: {msg}", file=sys.stderr)
    sys.exit(2)


def load(path, optional=True):
    if not os.path.isfile(path):
        if optional:
            return None
        fail(f"{path}: no such file; expected a run folder made by tools/run")
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        if optional:
            return None
        fail(f"{path}: not readable JSON ({e})")


def sim_summary(path):
    """Figures from the summary drumbeat-sim prints on stdout (logs/sim.log)."""
    out = {}
    try:
        text = open(path, encoding="utf-8", errors="replace").read()
    except OSError:
        return out
    patterns = {
        "simulated": r"^simulated\s+(.+)$",
        "wall": r"^wall time\s+([0-9.eE+-]+) s",
        "steps_per_s": r"([0-9.eE+-]+) steps/s",
        "particle_steps": r"([0-9.eE+-]+) particle-steps/s",
        "closure": r"^closure\s+(.+)$",
        "energy": r"^energy\s+(.+)$",
        "settling": r"^settling\s+(.+)$",
    }
    for key, pat in patterns.items():
        m = re.search(pat, text, re.M)
        if m:
            out[key] = m.group(1).strip()
    return out


def fmt(v, spec=".4g", unit=""):
    if v is None:
        return "n/a"
    return f"{v:{spec}}{(' ' + unit) if unit else ''}"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rundir", help="run folder made by tools/run")
    p.add_argument("--elapsed", type=float, help="wall-clock seconds tools/run took so far")
    args = p.parse_args()
    rd = args.rundir
    if not os.path.isdir(rd):
        fail(f"{rd}: no such folder; expected a run folder made by tools/run")
    info = load(os.path.join(rd, "info.json"), optional=False)
    if not isinstance(info, dict) or "particles" not in info:
        fail(f"{rd}/info.json: no field 'particles'; expected the JSON of 'drumbeat-analyze info'")
    rrte = load(os.path.join(rd, "rrte.json"))
    if isinstance(rrte, list):
        rrte = rrte[0] if rrte else None
    si = load(os.path.join(rd, "si.json"))
    live = load(os.path.join(rd, "live-rrte.json"))
    sim = sim_summary(os.path.join(rd, "logs", "sim.log"))

    final_si = None
    if si and si.get("frames"):
        defined = [f for f in si["frames"] if f.get("si") is not None]
        if defined:
            final_si = (defined[-1]["time"], defined[-1]["si"])
    drum = info.get("drum", {})
    species = ", ".join(f"{s['particles']} {s['name']} ({s['role']}, {s['diameter'] * 1e3:.3g} mm)"
                        for s in info.get("species", []))
    pair_counts = ", ".join(f"{q['name']} {q['events']}" for q in info.get("pairs", []))
    rows = [
        ("scene", f"{info.get('scene')} (run {info.get('run_id')})"),
        ("drum", f"D = {drum.get('diameter')} m, L = {drum.get('length')} m, {fmt(drum.get('speed_rpm'), '.3g')} rpm"),
        ("particles", f"{info['particles']}: {species}"),
        ("simulated time", sim.get("simulated", f"{info.get('end_time')} s")),
        ("settling", sim.get("settling", "n/a")),
        ("wall time (rotation)", f"{sim['wall']} s" if "wall" in sim else "n/a"),
        ("speed", f"{sim.get('particle_steps', 'n/a')} particle-steps/s ({sim.get('steps_per_s', 'n/a')} steps/s)"),
        ("events", f"{info.get('events')} ({pair_counts})"),
        ("frames", f"{info.get('frames', {}).get('count')}"),
        ("energy", sim.get("energy", "n/a")),
        ("ledger closure", sim.get("closure", "n/a")),
        ("total RRTE", (f"{fmt(rrte.get('total_rrte'))} W per particle "
                        f"({', '.join(rrte.get('pairs', []))}, window [{rrte['window'][0]:.4g}, {rrte['window'][1]:.4g}) s)")
                       if rrte and rrte.get("window") else "n/a"),
        ("live total RRTE", f"{fmt(live.get('total_rrte'))} W per particle" if isinstance(live, dict) else "n/a"),
        ("final SI", f"{final_si[1]:.3f} at t = {final_si[0]:.3g} s" if final_si else "n/a"),
    ]
    if args.elapsed is not None:
        rows.append(("tools/run wall time", f"{args.elapsed:.0f} s"))

    lines = [f"# drumbeat run: {info.get('scene')}", "", f"Folder `{os.path.abspath(rd)}`.", "",
             "| figure | value |", "|---|---|"]
    lines += [f"| {k} | {str(v).replace('|', '/')} |" for k, v in rows]
    lines += ["", "## Files", ""]
    for fname, what in [("run.h5", "the run (HDF5, docs/HDF5_LAYOUT.md)"),
                        ("run.xmf", "XDMF sidecar: open in ParaView for the particle frames"),
                        ("scene.json", "the scene as given"),
                        ("info.json", "drumbeat-analyze info"), ("rrte.json", "drumbeat-analyze rrte --grid 20"),
                        ("rrte.h5", "the same RRTE with its 3-D field per cell (--format h5)"),
                        ("rrte.xmf", "open in ParaView to slice the 3-D RRTE field"),
                        ("live-rrte.json", "final RRTE of drumbeat-analyze live (streamed)"),
                        ("si.json", "drumbeat-analyze si"), ("spectrum.json", "drumbeat-analyze spectrum --pairs all"),
                        ("timeseries.json", "drumbeat-analyze timeseries"), ("logs/", "the log of every step")]:
        if os.path.exists(os.path.join(rd, fname)):
            lines.append(f"* [`{fname}`]({fname}): {what}")
    lines += ["", "## Plots", ""]
    plots_dir = os.path.join(rd, "plots")
    pngs = sorted(f for f in os.listdir(plots_dir) if f.endswith(".png")) if os.path.isdir(plots_dir) else []
    order = list(CAPTIONS)
    pngs.sort(key=lambda f: (order.index(re.sub(r"-\d+$", "", f[:-4])) if re.sub(r"-\d+$", "", f[:-4]) in order
                             else len(order), f))
    if not pngs:
        lines.append("No plots were made.")
    for f in pngs:
        stem = f[:-4]
        caption = CAPTIONS.get(stem, CAPTIONS.get(re.sub(r"-\d+$", "", stem), stem))
        lines += [f"### {caption}", "", f"![{caption}](plots/{f})", "", f"[plots/{f}](plots/{f})", ""]
    out = os.path.join(rd, "report.md")
    with open(out, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    print(out)


if __name__ == "__main__":
    main()
