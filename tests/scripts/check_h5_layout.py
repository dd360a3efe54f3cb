#!/usr/bin/python3
"""Checks a drumbeat run file against the schema v1 layout (docs/DESIGN.md §7, docs/HDF5_LAYOUT.md) with
h5py only: every name exists with its dtype and shape, the columns agree with the event count,
/events/energy is the float32 sum of its parts, time is sorted and the time index is consistent.

usage: check_h5_layout.py RUN.h5 [--events N]     exit 0 if the file conforms, 1 otherwise
"""
import argparse
import sys

import h5py
import numpy as np

LEDGER = ["time", "kinetic", "rotational", "gravitational", "elastic", "drive_work",
          "dissipated_normal", "dissipated_tangential", "dissipated_rolling", "drum_torque"]

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
    return condition


def dataset(f, name, dtype, shape_tail=None, rows=None):
    """Requires f[name] to be a dataset of `dtype`, shape (rows, *shape_tail), uncompressed."""
    if not check(name in f and isinstance(f[name], h5py.Dataset), f"{name}: missing"):
        return None
    d = f[name]
    if dtype is not None:  # None: any fixed-length string, checked by the caller
        check(d.dtype == np.dtype(dtype), f"{name}: dtype {d.dtype}, expected {np.dtype(dtype)}")
    if shape_tail is not None:
        check(d.shape[1:] == tuple(shape_tail), f"{name}: shape {d.shape}, row shape {shape_tail}")
    if rows is not None:
        check(d.shape[0] == rows, f"{name}: {d.shape[0]} rows, expected {rows}")
    check(d.compression is None, f"{name}: compressed ({d.compression}); v1 needs no plugin")
    return d


def attribute(obj, name, dtype=None):
    if not check(name in obj.attrs, f"{obj.name} attribute {name}: missing"):
        return None
    value = obj.attrs[name]
    if dtype is not None:
        check(np.asarray(value).dtype == np.dtype(dtype),
              f"{obj.name} attribute {name}: dtype {np.asarray(value).dtype}, expected {dtype}")
    return value


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("path")
    parser.add_argument("--events", type=int, default=None)
    args = parser.parse_args()

    with h5py.File(args.path, "r") as f:
        meta = f["/meta"] if check("/meta" in f, "/meta: missing") else None
        if meta is None:
            return 1
        check(attribute(meta, "schema_version", "<u4") == 1, "schema_version != 1")
        for name in ["drum_diameter", "drum_length", "drum_speed", "frame_interval",
                     "segment_interval", "end_time"]:
            attribute(meta, name, "<f8")
        for name in ["seed", "event_count", "frame_count", "ledger_count"]:
            attribute(meta, name, "<u8")
        check(attribute(meta, "complete", "u1") == 1, "complete != 1")
        for name in ["run_id", "software_version"]:
            check(isinstance(attribute(meta, name), (bytes, str)), f"{name}: not a string")

        scene = f.get("/meta/scene")
        check(scene is not None and scene.shape == () and scene.dtype.kind == "S",
              "/meta/scene: not a scalar string")
        pairs = f.get("/meta/pairs")
        if check(pairs is not None and pairs.ndim == 1 and pairs.dtype.kind == "S",
                 "/meta/pairs: not a 1-D string dataset"):
            npairs = pairs.shape[0]
            first = attribute(pairs, "first", "<i4")
            second = attribute(pairs, "second", "<i4")
            check(len(first) == npairs and len(second) == npairs, "pairs first/second length")
        species = f.get("/meta/species")
        nspecies = species["name"].shape[0] if species is not None else 0
        for name in ["name", "role", "material"]:
            d = dataset(f, f"/meta/species/{name}", None, (), nspecies)
            check(d is not None and d.dtype.kind == "S", f"/meta/species/{name}: not strings")
        for name in ["diameter", "density"]:
            dataset(f, f"/meta/species/{name}", "<f8", (), nspecies)
        check(set(pairs.asstr()[()]) >= {"abrasive-media", "media-wall"}, "pair names")

        sp = dataset(f, "/particles/species", "u1", ())
        n_particles = sp.shape[0] if sp is not None else 0
        check(sp is None or int(sp[()].max(initial=0)) < max(nspecies, 1), "species index range")
        dataset(f, "/particles/radius", "<f4", (), n_particles)

        n = f["/events/time"].shape[0] if "/events/time" in f else -1
        if args.events is not None:
            check(n == args.events, f"event count {n}, expected {args.events}")
        check(int(meta.attrs["event_count"]) == n, "/meta event_count != rows of /events/time")
        time = dataset(f, "/events/time", "<f8", (), n)[()]
        dataset(f, "/events/position", "<f4", (3,), n)
        pair = dataset(f, "/events/pair", "u1", (), n)[()]
        check(int(pair.max(initial=0)) < npairs, "/events/pair outside the pair table")
        energy = dataset(f, "/events/energy", "<f4", (), n)[()]
        parts = [dataset(f, f"/events/energy_{p}", "<f4", (), n)[()]
                 for p in ["normal", "tangential", "rolling"]]
        dataset(f, "/events/impact_speed", "<f4", (), n)
        kind = dataset(f, "/events/kind", "u1", (), n)[()]
        check(int(kind.max(initial=0)) <= 1, "/events/kind outside {0, 1}")
        if "/events/ids" in f:
            dataset(f, "/events/ids", "<u4", (2,), n)
        # float32 sum in the writer's order: (normal + tangential) + rolling, bit for bit.
        total = (parts[0] + parts[1]) + parts[2]
        check(total.dtype == np.float32 and np.array_equal(energy, total),
              "/events/energy != energy_normal + energy_tangential + energy_rolling")
        check(bool(np.all(np.diff(time) >= 0)), "/events/time is not sorted")

        events = f["/events"]
        stride = int(attribute(events, "index_stride", "<u8"))
        attribute(events, "chunk_rows", "<u8")
        itime = dataset(f, "/events/index_time", "<f8", ())[()]
        irow = dataset(f, "/events/index_row", "<u8", ())[()]
        expected_rows = np.arange(0, n, stride, dtype=np.uint64)
        check(np.array_equal(irow, expected_rows), "index_row != 0, K, 2K, ... below the count")
        check(len(itime) == len(irow) and np.array_equal(itime, time[irow.astype(np.int64)]),
              "index_time[j] != time[index_row[j]]")

        nframes = int(meta.attrs["frame_count"])
        dataset(f, "/frames/time", "<f8", (), nframes)
        dataset(f, "/frames/position", "<f4", (n_particles, 3), nframes)
        dataset(f, "/frames/velocity", "<f4", (n_particles, 3), nframes)
        nledger = int(meta.attrs["ledger_count"])
        for name in LEDGER:
            dataset(f, f"/ledger/{name}", "<f8", (), nledger)

    for message in failures:
        print(f"{args.path}: {message}", file=sys.stderr)
    if not failures:
        print(f"{args.path}: schema v1 layout OK ({n} events)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
