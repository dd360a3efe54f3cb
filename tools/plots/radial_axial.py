#!/usr/bin/python3
"""Radial against axial segregation over time: 1 − M̄ from `drumbeat-analyze lacey` (the Lacey
index of each radial section, i.e. z layer of the grid, averaged over the sections: 0 = each
cross-section randomly mixed, 1 = each cross-section fully segregated) beside the axial SI(t) of
`drumbeat-analyze si` (ACNN, 1 = segregated). Which curve rises first answers the paper's
"radial segregation before axial".

Usage: radial_axial.py LACEY.json [--si SI.json] [--middle-third] --out radial-axial.png
"""
import argparse

import plotlib
from plotlib import plt


def section_mean(frame, middle_third=False):
    """Mean Lacey index M over the sections of one frame that have one (None if none has)."""
    sections = frame["sections"]
    if middle_third:
        n = len(sections)
        sections = sections[n // 3: n - n // 3]
    vals = [s["index"] for s in sections if s.get("index") is not None]
    return sum(vals) / len(vals) if vals else None


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("lacey", help="JSON of drumbeat-analyze lacey (frames with sections)")
    p.add_argument("--si", help="JSON of drumbeat-analyze si of the same run (optional)")
    p.add_argument("--middle-third", action="store_true",
                   help="also draw the mean over the middle third of the sections")
    p.add_argument("--out", default="radial-axial.png", help="output PNG (default radial-axial.png)")
    args = p.parse_args()
    d = plotlib.load_json(args.lacey, "lacey", ["frames"])[0]
    for fr in d["frames"]:
        if not isinstance(fr, dict) or "sections" not in fr or "time" not in fr:
            plotlib.fail(f"{args.lacey}: a frame without 'time' and 'sections'; expected the JSON of "
                         "'drumbeat-analyze lacey'")
    fig, ax = plt.subplots(figsize=(7, 4.2))
    pts = [(fr["time"], section_mean(fr)) for fr in d["frames"]]
    pts = [(t, 1.0 - m) for t, m in pts if m is not None]
    if not pts:
        plotlib.fail(f"{args.lacey}: no frame with a defined section index; expected a run with frames")
    t, r = zip(*pts)
    ax.plot(t, r, marker="o", ms=2, label="radial: 1 − mean section Lacey M")
    if args.middle_third:
        mid = [(fr["time"], section_mean(fr, True)) for fr in d["frames"]]
        mid = [(t_, 1.0 - m) for t_, m in mid if m is not None]
        if mid:
            tm, rm = zip(*mid)
            ax.plot(tm, rm, ms=2, ls="--", label="radial, middle third of the axis")
    if args.si:
        s = plotlib.load_json(args.si, "si", ["frames"])[0]
        sp = [(fr["time"], fr["si"]) for fr in s["frames"] if fr.get("si") is not None]
        if sp:
            ts, ss = zip(*sp)
            ax.plot(ts, ss, marker="s", ms=2, label="axial: SI (ACNN)")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("segregation (0 = mixed, 1 = segregated)")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"radial vs axial segregation — run {plotlib.short_run(d.get('run'))}")
    plotlib.save(fig, args.out)


if __name__ == "__main__":
    main()
