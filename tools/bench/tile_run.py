#!/usr/bin/python3
"""tile_run.py IN OUT N: OUT = IN (an uncompressed run file) with its events repeated N times,
copy k shifted by k × end_time in time; the time index (/events/index_row, index_time),
/meta event_count and end_time rebuilt; frames and everything else as in IN. Makes a large run
for the replay and service benchmarks from a short real one (docs/PERFORMANCE.md "Service queries
on a cached run": a 0.1-s paper-F10-n40 run tiled 270 times, 10^8 events)."""
import shutil
import sys

import h5py
import numpy as np


def main():
    if len(sys.argv) != 4:
        raise SystemExit("usage: tile_run.py IN OUT N")
    src, dst, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    if n < 1:
        raise SystemExit(f"N = {n}; allowed: N >= 1")
    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        e, m = f["events"], f["meta"]
        end = float(m.attrs["end_time"])
        rows = int(m.attrs["event_count"])
        names = [k for k in e.keys() if k not in ("index_row", "index_time")]
        data = {k: e[k][:rows] for k in names}
        for k in names:
            e[k].resize((rows * n,) + e[k].shape[1:])
        for c in range(1, n):
            for k in names:
                e[k][c * rows:(c + 1) * rows] = data[k] + c * end if k == "time" else data[k]
        stride = int(e.attrs["index_stride"])
        idx = np.arange(0, rows * n, stride, dtype=np.uint64)
        e["index_row"].resize((len(idx),))
        e["index_row"][:] = idx
        e["index_time"].resize((len(idx),))
        e["index_time"][:] = e["time"][:][idx.astype(np.int64)]
        m.attrs["event_count"] = np.uint64(rows * n)
        m.attrs["end_time"] = end * n


if __name__ == "__main__":
    main()
