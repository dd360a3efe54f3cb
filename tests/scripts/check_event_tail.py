#!/usr/bin/python3
"""Reads the events of a compressed run file cut by a kill with h5py alone, as docs/HDF5_LAYOUT.md
"Compressed files written live" says (rows [0, E) from /events, E = the shortest event column,
rows [E, event_count) from /events_tail), and checks them against `drumbeat-analyze info` of the
same file (RunFileReader): the event count and the events of each pair; times sorted, the time
index on its rows, energy = the float32 sum of its parts.

usage: check_event_tail.py RUN.h5 INFO.json     exit 0 if they agree, 1 otherwise
"""
import json
import sys

import h5py
import numpy as np

COLUMNS = ["time", "position", "pair", "energy", "energy_normal", "energy_tangential",
           "energy_rolling", "impact_speed", "kind"]


def event_columns(f):
    """Every event column of run file `f` (an open h5py.File), rows [0, /meta event_count)."""
    n = int(f["meta"].attrs["event_count"])
    names = [c for c in COLUMNS + ["ids"] if c in f["events"]]
    stored = min(f["events"][c].shape[0] for c in names)
    out = {}
    for c in names:
        head = f["events"][c][:min(n, stored)]
        if n > stored:  # the rest is in the event tail
            head = np.concatenate([head, f["events_tail"][c][:n - stored]])
        out[c] = head
    return out, stored


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    info = json.load(open(sys.argv[2]))
    failures = []
    with h5py.File(sys.argv[1], "r") as f:
        if "events_tail" not in f:
            raise SystemExit(f"{sys.argv[1]}: no /events_tail: the test would prove nothing")
        e, stored = event_columns(f)
        n = len(e["time"])
        it, ir = f["events/index_time"][()], f["events/index_row"][()]
        stride = int(f["events"].attrs["index_stride"])
    if n != info["events"]:
        failures.append(f"h5py reads {n} events, drumbeat-analyze info {info['events']}")
    pairs = np.bincount(e["pair"], minlength=len(info["pairs"]))
    for p in info["pairs"]:
        if pairs[p["index"]] != p["events"]:
            failures.append(f"pair {p['name']}: h5py {pairs[p['index']]}, info {p['events']}")
    if np.any(np.diff(e["time"]) < 0):
        failures.append("times out of order")
    good = ir[ir < n]
    if not np.array_equal(good, np.arange(len(good), dtype=np.uint64) * stride) or \
            not np.array_equal(it[:len(good)], e["time"][good.astype(np.int64)]):
        failures.append("the time index does not match the rows")
    total = (e["energy_normal"] + e["energy_tangential"]) + e["energy_rolling"]
    if not np.array_equal(total.astype(np.float32), e["energy"]):
        failures.append("energy is not the sum of its parts")
    for m in failures:
        print("check_event_tail: FAIL:", m)
    if not failures:
        print(f"check_event_tail: OK: {n} events, {stored} in /events, {n - stored} in the tail")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
