"""drumbeat.export_csv: a run as the CSV files of ``drumbeat-analyze import`` (docs/IMPORT.md)."""

import csv

_KINDS = ("closed", "segment")


def _text(v):
    # repr of the value as a Python float: the shortest text that reads back to the same number
    # (a float32 column reads back exactly after the import's cast to float32).
    return repr(float(v))


def export_csv(run, events_path, frames_path=None, window=None):
    """Writes the events of `run` (a drumbeat.Run) to `events_path` in the collision CSV of
    ``drumbeat-analyze import`` (time, x, y, z, pair, energy_normal, energy_tangential,
    energy_rolling, impact_speed, kind), and with `frames_path` its frames to the particle CSV
    (time, id, species, x, y, z, vx, vy, vz, radius); `window` (t0, t1) limits both. Numbers are
    written so that they read back exactly; `import` of these files with the run's scene gives
    the same events and frames."""
    ev = run.events(window=window)
    pairs = run.pairs
    with open(events_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "x", "y", "z", "pair", "energy_normal", "energy_tangential",
                    "energy_rolling", "impact_speed", "kind"])
        for k in range(len(ev["time"])):
            p = ev["position"][k]
            w.writerow([_text(ev["time"][k]), _text(p[0]), _text(p[1]), _text(p[2]),
                        pairs[ev["pair"][k]], _text(ev["energy_normal"][k]),
                        _text(ev["energy_tangential"][k]), _text(ev["energy_rolling"][k]),
                        _text(ev["impact_speed"][k]), _KINDS[ev["kind"][k]]])
    if frames_path is None:
        return
    fr = run.frames(window=window, velocities=True)
    names = [s["name"] for s in run.species]
    with open(frames_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "id", "species", "x", "y", "z", "vx", "vy", "vz", "radius"])
        for k, t in enumerate(fr["time"]):
            for i in range(fr["position"].shape[1]):
                p = fr["position"][k, i]
                v = fr["velocity"][k, i]
                w.writerow([_text(t), i, names[fr["species"][i]], _text(p[0]), _text(p[1]),
                            _text(p[2]), _text(v[0]), _text(v[1]), _text(v[2]),
                            _text(fr["radius"][i])])
