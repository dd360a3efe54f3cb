#!/usr/bin/python3
"""service_bench.py ENDPOINT RUN [--rounds R] [--label L]: repeated-query latency of a running
`drumbeat-analyze serve`. The first query loads RUN into the cache (cold: the `info` request's time); then R rounds of
queries from the cache (warm): grids 10, 37, 25, 20, 30, 12, 40, 16 over the whole run, grid 20
on another window (the middle fifth of the run), grid 20 with the abrasive-media pairs only, and
grids 10 + 20 + 37 in one query. Prints each query's elapsed_s (the service's own time) and the
client's round-trip time, then the median of the warm elapsed_s per kind of query.

Needs pyzmq (Debian: python3-zmq)."""
import argparse
import json
import statistics
import time

import zmq


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("endpoint")
    ap.add_argument("run")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--label", default="")
    a = ap.parse_args()
    s = zmq.Context().socket(zmq.REQ)
    s.RCVTIMEO = 600_000
    s.connect(a.endpoint)

    def ask(req):
        t = time.perf_counter()
        s.send_string(json.dumps(req))
        r = json.loads(s.recv_string())
        wall = time.perf_counter() - t
        if not r.get("ok"):
            raise SystemExit(f"error: {r}")
        return r["result"], wall

    info, load_wall = ask({"op": "info", "run": a.run}) # loads the run when not cached
    t0, t1 = info["span"]
    mid = [t0 + 0.4 * (t1 - t0), t0 + 0.6 * (t1 - t0)]
    base = {"op": "rrte", "run": a.run, "normalize": "none"}
    queries = [("grid %d" % g, dict(base, grid=g)) for g in (10, 37, 25, 20, 30, 12, 40, 16)]
    queries += [("grid 20, middle fifth", dict(base, grid=20, window=mid)),
                ("grid 20, abrasive-media", dict(base, grid=20, pairs=["abrasive-media"])),
                ("grids 10+20+37", dict(base, grid=[10, 20, 37]))]
    r, wall = ask(dict(base, grid=20))
    print(f"{a.label} cold: info (cache {info['cache']}) {load_wall:.3f} s, then grid 20 "
          f"elapsed_s {r['elapsed_s']:.3f} client {wall:.3f} s")
    warm = {}
    for k in range(a.rounds):
        for name, q in queries:
            r, wall = ask(q)
            warm.setdefault(name, []).append(r["elapsed_s"])
            print(f"{a.label} round {k} {name:24s} cache {r['cache']} events "
                  f"{r['events_scanned']} elapsed_s {r['elapsed_s']:.4f} client {wall:.4f} s")
    single = [v for n, vs in warm.items() if n.startswith("grid ") and "," not in n for v in vs]
    print(f"{a.label} median warm elapsed_s: one grid, whole run {statistics.median(single):.4f} s "
          f"({len(single)} queries)")
    for name in ("grid 20, middle fifth", "grid 20, abrasive-media", "grids 10+20+37"):
        print(f"{a.label} median warm elapsed_s: {name} {statistics.median(warm[name]):.4f} s")
    stats, _ = ask({"op": "stats"})
    print(f"{a.label} cache: {json.dumps(stats['cache'])}")


if __name__ == "__main__":
    main()
