#!/usr/bin/python3
"""Compare two drumbeat run files bit for bit: every dataset (dtype, shape, bytes) and every
attribute of every group and dataset, /checkpoint included, except the /meta attributes named
with --except (run_id by default: a run resumed in its file keeps its id, another run has its own).

Usage: compare_resumed.py A.h5 B.h5 [--except NAME]... [--groups events,frames,ledger]
--groups: compare only datasets under these top-level groups (and no attributes but /meta's).
Exit 0 if equal, 1 with a list of differences, 2 on a missing or unreadable file.
"""
import argparse
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit(f"compare_resumed.py: error: {e} (run with Debian's /usr/bin/python3)")


def objects(f, groups):
    out = {"/": f}

    def visit(name, obj):
        if groups is None or name.split("/")[0] in groups:
            out["/" + name] = obj

    f.visititems(visit)
    return out


def same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--except", dest="skip", action="append", default=None)
    p.add_argument("--groups", default=None)
    args = p.parse_args()
    skip = set(args.skip if args.skip is not None else ["run_id"])
    groups = None if args.groups is None else set(args.groups.split(","))
    try:
        fa, fb = h5py.File(args.a, "r"), h5py.File(args.b, "r")
    except OSError as e:
        print(f"compare_resumed.py: error: {e}", file=sys.stderr)
        return 2
    oa, ob = objects(fa, groups), objects(fb, groups)
    problems = []
    for name in sorted(set(oa) | set(ob)):
        if name not in oa or name not in ob:
            problems.append(f"{name}: only in {'A' if name in oa else 'B'}")
            continue
        a, b = oa[name], ob[name]
        if isinstance(a, h5py.Dataset) != isinstance(b, h5py.Dataset):
            problems.append(f"{name}: a dataset in one file only")
            continue
        if isinstance(a, h5py.Dataset) and not same(a[()], b[()]):
            problems.append(f"{name}: contents differ")
        if groups is not None and name != "/meta":
            continue
        for key in sorted(set(a.attrs) | set(b.attrs)):
            if name == "/meta" and key in skip:
                continue
            if key not in a.attrs or key not in b.attrs or not same(a.attrs[key], b.attrs[key]):
                problems.append(f"{name} attribute {key}: {a.attrs.get(key)!r} vs "
                                f"{b.attrs.get(key)!r}")
    if "/meta" not in oa and groups is not None:
        for key in sorted(set(fa["meta"].attrs) | set(fb["meta"].attrs)):
            if key not in skip and not same(fa["meta"].attrs.get(key), fb["meta"].attrs.get(key)):
                problems.append(f"/meta attribute {key} differs")
    n = fa["events/time"].shape[0]
    if n == 0:
        problems.append("no events: the comparison would prove nothing")
    if problems:
        print("runs differ:\n  " + "\n  ".join(problems[:40]))
        return 1
    print(f"identical: {n} events, {fa['frames/time'].shape[0]} frames, {len(oa)} objects")
    return 0


if __name__ == "__main__":
    sys.exit(main())
