#!/usr/bin/python3
"""paper_findings.py — the paper's findings, point by point, from our runs (docs/VALIDATION.md).

For each run file given (the paper scenes, e.g. runs/paper/F10-n40.h5) it runs drumbeat-analyze
(info, repose, si, rrte on grid 10 per window, timeseries) into OUT/<run name>/, draws SI(t) of
all runs together, each run's axial media-fraction profile and RRTE maps with the plot scripts
of tools/plots/, and writes OUT/findings.json and OUT/findings.md with the figures that the
paper's claims are compared against:

  * dynamic angle of repose (centroid and surface estimators) over [t_end − 2, t_end) and per
    second;
  * radial before axial segregation: R(t) = 1 − mean Lacey index of the cross-sections (z layers
    of the 20x20x10 grid RADIAL_GRID, each against its own media fraction) beside the ACNN SI(t)
    (axial), the time each reaches half its final level, and which species holds the core: the media volume
    fraction of the bed's core vs its outer half, for the whole bed and slab by slab along the
    axis (so the end-cap bands do not mask a radial core);
  * axial bands: the media fraction of the end slabs against the middle slabs, last frame;
  * SI(t): value at each whole second, time to reach 90 % of its final value;
  * total RRTE per window against SI (timeseries), and the RRTE maps along the axis.

    /usr/bin/python3 tools/study/paper_findings.py RUN.h5 [RUN.h5 ...] [--out docs/paper]
"""
import argparse
import json
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(os.environ.get("BUILD_DIR", os.path.join(ROOT, "build")), "bin")
PLOTS = os.path.join(ROOT, "tools", "plots")
PY = "/usr/bin/python3"


def analyze(args, out):
    cmd = [os.path.join(BIN, "drumbeat-analyze")] + args + ["--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"paper_findings: {' '.join(cmd)} failed: {p.stderr.strip()}")
    with open(out) as f:
        return json.load(f)


def plot(script, args):
    p = subprocess.run([PY, os.path.join(PLOTS, script)] + args, capture_output=True, text=True)
    if p.returncode != 0:
        print(f"paper_findings: warning: {script} failed: {p.stderr.strip()}", file=sys.stderr)


def bed_frames(run):
    """Yields (time, positions (N×3, f8), particle volume ∝ r³, is-media mask, drum length) for
    each frame of a run file."""
    import h5py
    import numpy as np
    with h5py.File(run, "r") as f:
        times = f["/frames/time"][...]
        species = f["/particles/species"][...]
        radius = f["/particles/radius"][...].astype("f8")
        roles = [r.decode() if isinstance(r, bytes) else str(r) for r in f["/meta/species/role"][...]]
        media = np.array([roles[s] == "media" for s in species])
        length = float(f["/meta"].attrs["drum_length"])
        for k in range(len(times)):
            yield float(times[k]), f["/frames/position"][k].astype("f8"), radius ** 3, media, length


def core_minus_outer(x, vol, media):
    """Media volume fractions of the core (nearer than the median distance to the centroid in
    the x-y cross-section) and of the outer half of the particles x."""
    import numpy as np
    d = np.hypot(x[:, 0] - x[:, 0].mean(), x[:, 1] - x[:, 1].mean())
    core = d <= np.median(d)
    return (vol[core & media].sum() / vol[core].sum(), vol[~core & media].sum() / vol[~core].sum())


def radial_core_media(run):
    """Radial segregation per frame: the media volume fraction of the bed's core against its
    periphery. In the cross-section, each particle's distance from the bed's centroid (all
    particles, x-y) splits the bed at the median distance into a core half and an outer half (by
    count); well mixed, both hold the overall media fraction; radially segregated (small beads in
    the core), the core holds less media."""
    out = []
    for t, x, vol, media, _ in bed_frames(run):
        fc, fo = core_minus_outer(x, vol, media)
        out.append((t, float(fc), float(fo)))
    return out


def radial_core_media_slabs(run, slabs=10):
    """The same core/outer split, done in each of `slabs` axial slabs about that slab's own
    centroid and median distance, so that the axial bands (media at the end caps) do not mask a
    radial core: per frame, the mean over the slabs of (core − outer) media volume fraction, for
    all slabs and for the middle third of them (< 0: less media in the core, the classic radial
    core of small beads)."""
    import numpy as np
    out = []
    for t, x, vol, media, length in bed_frames(run):
        edges = np.linspace(0.0, length, slabs + 1)
        diffs = []
        for a in range(slabs):
            sel = (x[:, 2] >= edges[a]) & (x[:, 2] < edges[a + 1])
            if sel.sum() < 50:
                diffs.append(None)
                continue
            fc, fo = core_minus_outer(x[sel], vol[sel], media[sel])
            diffs.append(float(fc - fo))
        valid = [v for v in diffs if v is not None]
        mid = [v for v in diffs[slabs // 3: slabs - slabs // 3] if v is not None]
        out.append((t, sum(valid) / len(valid) if valid else None, sum(mid) / len(mid) if mid else None))
    return out


def pearson(pairs):
    """Pearson correlation of (a, b) pairs; None with fewer than 3 pairs or no spread."""
    if len(pairs) < 3:
        return None
    n = len(pairs)
    ma = sum(a for a, _ in pairs) / n
    mb = sum(b for _, b in pairs) / n
    sab = sum((a - ma) * (b - mb) for a, b in pairs)
    saa = sum((a - ma) ** 2 for a, _ in pairs)
    sbb = sum((b - mb) ** 2 for _, b in pairs)
    return sab / math.sqrt(saa * sbb) if saa > 0 and sbb > 0 else None


def first_reach(series, fraction):
    """Time at which a (t, value) series first reaches `fraction` of its final level (the mean of
    its last tenth, at least one point); None when the level is not positive."""
    if not series:
        return None
    tail = series[-max(1, len(series) // 10):]
    level = sum(v for _, v in tail) / len(tail)
    if level <= 0:
        return None
    return next((t for t, v in series if v >= fraction * level), None)


RADIAL_GRID = "20x20x10"  # cells 2 x 2 x 4 cm in the paper drums: 1.7 media diameters across


def radial_lacey(run, out, grid=RADIAL_GRID):
    """Radial segregation from the Lacey index of each cross-section (drumbeat-analyze lacey: one
    index per z layer of the grid, against that layer's own media fraction, so the axial bands do
    not enter): per frame R = 1 − mean over the layers of M (0 well mixed in every cross-section,
    1 fully segregated), for all layers and the middle third. Pattern-blind: a core of either
    species counts. Returns (series of (t, R_all, R_mid), the lacey JSON path)."""
    path = os.path.join(out, "lacey.json")
    la = analyze(["lacey", run, "--grid", grid], path)
    series = []
    for fr in la["frames"]:
        secs = fr["sections"]
        n = len(secs)
        vals = [s["index"] for s in secs if s.get("index") is not None]
        mid = [s["index"] for s in secs[n // 3: n - n // 3] if s.get("index") is not None]
        if vals:
            series.append((fr["time"], 1.0 - sum(vals) / len(vals), 1.0 - sum(mid) / len(mid) if mid else None))
    return series, path


def run_findings(run, out_root):
    name = os.path.splitext(os.path.basename(run))[0]
    out = os.path.join(out_root, name)
    os.makedirs(out, exist_ok=True)
    info = analyze(["info", run], os.path.join(out, "info.json"))
    t_end = info["time_span"][1]
    whole = f"0:{t_end}"
    fig = {"run": run, "scene": info.get("scene"), "simulated_s": t_end,
           "particles": info.get("particles")}
    rep = analyze(["repose", run], os.path.join(out, "repose.json"))
    fig["repose_per_second"] = {}
    whole_s = int(math.floor(t_end + 1e-6))
    for s in range(whole_s):
        vals = [f["centroid_deg"] for f in rep["frames"] if s <= f["t"] < s + 1 and f["centroid_deg"] is not None]
        surf = [f["surface_deg"] for f in rep["frames"] if s <= f["t"] < s + 1 and f["surface_deg"] is not None]
        fig["repose_per_second"][f"{s}-{s + 1}"] = {
            "centroid_deg": sum(vals) / len(vals) if vals else None,
            "surface_deg": sum(surf) / len(surf) if surf else None}
    late = [f for f in rep["frames"] if f["t"] >= max(0.0, t_end - 2.0)]
    c = [f["centroid_deg"] for f in late if f["centroid_deg"] is not None]
    s_ = [f["surface_deg"] for f in late if f["surface_deg"] is not None]
    fig["repose_last_2s"] = {"centroid_deg": sum(c) / len(c) if c else None,
                             "surface_deg": sum(s_) / len(s_) if s_ else None}
    si = analyze(["si", run, "--grid", "20"], os.path.join(out, "si.json"))
    frames = [f for f in si["frames"] if f["si"] is not None]
    fig["si_at"] = {str(s): min(frames, key=lambda f: abs(f["time"] - s))["si"] for s in range(int(t_end) + 1)} if frames else {}
    if frames:
        final = sum(f["si"] for f in frames[-10:]) / len(frames[-10:])
        fig["si_final"] = final
        reach = next((f["time"] for f in frames if f["si"] >= 0.9 * final), None) if final > 0 else None
        fig["si_t90_s"] = reach
        last = frames[-1]
        phi = [p for p in last["media_fraction"] if p is not None]
        n = len(phi)
        if n >= 6:
            ends = phi[: n // 6] + phi[-(n // 6):]
            mid = phi[n // 3: 2 * n // 3]
            fig["axial_media_fraction_last"] = {"end_sixths": sum(ends) / len(ends), "middle_third": sum(mid) / len(mid),
                                                "profile": last["media_fraction"], "t": last["time"]}
    radial = radial_core_media(run)
    fig["radial_core_media_per_second"] = {}
    for s in range(whole_s):
        rows = [r for r in radial if s <= r[0] < s + 1]
        if rows:
            fig["radial_core_media_per_second"][f"{s}-{s + 1}"] = {
                "core": sum(r[1] for r in rows) / len(rows), "outer": sum(r[2] for r in rows) / len(rows)}
    fig["radial_core_media_first_frame"] = {"core": radial[0][1], "outer": radial[0][2]} if radial else None
    slabbed = radial_core_media_slabs(run)
    fig["radial_core_minus_outer_per_slab_per_second"] = {}
    for s in range(whole_s):
        rows = [r for r in slabbed if s <= r[0] < s + 1 and r[1] is not None]
        if rows:
            mids = [r[2] for r in rows if r[2] is not None]
            fig["radial_core_minus_outer_per_slab_per_second"][f"{s}-{s + 1}"] = {
                "all_slabs": sum(r[1] for r in rows) / len(rows),
                "middle_third": sum(mids) / len(mids) if mids else None}
    lacey, lacey_path = radial_lacey(run, out)
    fig["radial_lacey_grid"] = RADIAL_GRID
    fig["radial_lacey_first_frame"] = lacey[0][1] if lacey else None
    fig["radial_lacey_per_second"] = {}
    for s in range(whole_s):
        rows = [r for r in lacey if s <= r[0] < s + 1]
        if rows:
            mids = [r[2] for r in rows if r[2] is not None]
            fig["radial_lacey_per_second"][f"{s}-{s + 1}"] = {
                "all_layers": sum(r[1] for r in rows) / len(rows),
                "middle_third": sum(mids) / len(mids) if mids else None}
    # Which comes first: the time each measure's rise above its first frame reaches half of its
    # final rise.
    base = lacey[0][1] if lacey else 0.0
    rel = [(t, r - base) for t, r, _ in lacey]
    si_series = [(f["time"], f["si"] - frames[0]["si"]) for f in frames] if frames else []
    fig["radial_vs_axial_t50_s"] = {"radial_lacey": first_reach(rel, 0.5),
                                    "axial_si": first_reach(si_series, 0.5)}
    for when, tag in [(min(2.0, t_end), "early"), (None, "last")]:
        plot("cross_section.py", [run, "--out", os.path.join(out, f"cross-section-{tag}.png")] +
             (["--time", str(when)] if when is not None else []))
    plot("radial_axial.py", [lacey_path, "--si", os.path.join(out, "si.json"), "--middle-third",
                             "--out", os.path.join(out, "radial-axial.png")])
    windows = [f"{s}:{s + 1}" for s in range(whole_s)]
    args = ["rrte", run, "--grid", "10"]
    for w in windows:
        args += ["--window", w]
    rr = analyze(args, os.path.join(out, "rrte.json"))
    rr = rr if isinstance(rr, list) else [rr]
    fig["total_rrte_per_second"] = {f"{r['window'][0]:g}-{r['window'][1]:g}": r["total_rrte"] for r in rr}
    last_window = rr[-1]
    axial = last_window["axial"]
    z_profile = []
    for k in range(len(axial[0])):
        col = [row[k] for row in axial if row[k] is not None]
        z_profile.append(sum(col) / len(col) if col else None)
    fig["rrte_axial_profile_last_window"] = z_profile
    width = 1.0 if t_end >= 3 else max(0.2, t_end / 5)
    ts = analyze(["timeseries", run, "--width", str(width), "--step", str(width / 2)],
                 os.path.join(out, "timeseries.json"))
    # Total RRTE against SI over the windows centred at t >= 1 s (after the initial lift), and
    # from t = 10 s where the run is that long.
    fig["pearson_rrte_si"] = {f"from_{t0:g}s": pearson([(p["total_rrte"], p["si"]) for p in ts["points"]
                                                         if p["t"] >= t0 and p.get("si") is not None
                                                         and p.get("total_rrte") is not None])
                              for t0 in (1.0, 10.0)}
    with open(os.path.join(out, "rrte-last.json"), "w") as f:
        json.dump(last_window, f)
    plot("rrte_maps.py", [os.path.join(out, "rrte-last.json"), "--info", os.path.join(out, "info.json"),
                          "--out", os.path.join(out, "rrte-map")])
    plot("profile.py", [os.path.join(out, "si.json"), "--out", os.path.join(out, "profile.png")])
    plot("rrte_vs_si.py", [os.path.join(out, "timeseries.json"), "--out", os.path.join(out, "rrte-vs-si.png")])
    return name, fig


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "paper"))
    a = ap.parse_args()
    for r in a.runs:
        if not os.path.exists(r):
            sys.exit(f"paper_findings: error: run file {r} does not exist")
    os.makedirs(a.out, exist_ok=True)
    findings = dict(run_findings(r, a.out) for r in a.runs)
    sis = [os.path.join(a.out, n, "si.json") for n in findings]
    plot("si.py", sis + sum([["--label", n] for n in findings], []) + ["--out", os.path.join(a.out, "si.png")])
    with open(os.path.join(a.out, "findings.json"), "w") as f:
        json.dump(findings, f, indent=1)
    print(json.dumps(findings, indent=1)[:4000])
    return 0


if __name__ == "__main__":
    sys.exit(main())
