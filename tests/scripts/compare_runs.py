#!/usr/bin/python3
"""Compare two drumbeat run files dataset by dataset, bit for bit (h5py).

Usage: compare_runs.py [--ignore-meta NAME ...] A.h5 B.h5
Every dataset under /events, /frames, /ledger and /particles, and /meta/scene, must exist in both
files with the same dtype, shape and bytes; the /meta attributes must be equal, except those named
by --ignore-meta (e.g. run_id, for two separate runs). Exit 0 if
identical, 1 with a list of differences otherwise, 2 on a missing or unreadable file.
"""
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit(f"compare_runs.py: error: {e} (run with Debian's /usr/bin/python3)")


def datasets(f):
    out = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and name.split("/")[0] in (
                "events", "frames", "ledger", "particles", "meta"):
            out[name] = obj

    f.visititems(visit)
    return out


def main(argv):
    ignored = set()
    while len(argv) > 2 and argv[1] == "--ignore-meta":
        ignored.add(argv[2])
        argv = argv[:1] + argv[3:]
    if len(argv) != 3:
        sys.exit("usage: compare_runs.py [--ignore-meta NAME ...] A.h5 B.h5")
    try:
        fa, fb = h5py.File(argv[1], "r"), h5py.File(argv[2], "r")
    except OSError as e:
        print(f"compare_runs.py: error: {e}", file=sys.stderr)
        return 2
    da, db = datasets(fa), datasets(fb)
    problems = []
    for name in sorted(set(da) | set(db)):
        if name not in da or name not in db:
            problems.append(f"{name}: only in {'A' if name in da else 'B'}")
            continue
        a, b = da[name][()], db[name][()]
        a, b = np.asarray(a), np.asarray(b)
        if a.dtype != b.dtype or a.shape != b.shape:
            problems.append(f"{name}: {a.dtype}{a.shape} vs {b.dtype}{b.shape}")
        elif a.tobytes() != b.tobytes():
            problems.append(f"{name}: contents differ")
    ma, mb = dict(fa["meta"].attrs), dict(fb["meta"].attrs)
    for key in sorted((set(ma) | set(mb)) - ignored):
        if key not in ma or key not in mb or np.asarray(ma[key]).tobytes() != np.asarray(
                mb[key]).tobytes():
            problems.append(f"/meta attribute {key}: {ma.get(key)!r} vs {mb.get(key)!r}")
    n = fa["events/time"].shape[0]
    if n == 0:
        problems.append("no events: the comparison would prove nothing")
    if problems:
        print("runs differ:\n  " + "\n  ".join(problems))
        return 1
    print(f"identical: {n} events, {fa['frames/time'].shape[0]} frames, "
          f"{len(da)} datasets")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
