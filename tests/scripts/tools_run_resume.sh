#!/bin/sh
# tools/run --resume (docs/USER_GUIDE.md "Resume and branch"): a tools/run folder of a 0.1-s
# tiny-drum run carried on to 0.2 s holds the run file a straight 0.2-s run writes (every event,
# frame, ledger and particle dataset and every /meta attribute but run_id), and its analyses,
# plots and report are redone over the whole 0.2 s; a folder that is no run folder is refused.
# Usage: tools_run_resume.sh ROOT BUILD_DIR WORKDIR PYTHON
set -eu
root=$1 build=$2 work=$3 py=$4
rm -rf "$work" && mkdir -p "$work"
scene="$root/tests/scenes/tiny-drum.json"
export SKIP_BUILD=1 BUILD_DIR="$build" RUNS_DIR="$work/runs" PYTHON="$py"
"$root/tools/run" "$scene" --duration 0.1 --threads 1 >"$work/first.log" 2>&1 ||
    { cat "$work/first.log"; exit 1; }
dir=$(ls -d "$work"/runs/tiny-drum-*)
"$root/tools/run" --resume "$dir" --duration 0.2 --threads 1 >"$work/resume.log" 2>&1 ||
    { cat "$work/resume.log"; exit 1; }
grep -q "report: $dir/report.md" "$work/resume.log" || { echo "FAIL: no report line"; exit 1; }
"$build/bin/drumbeat-sim" "$scene" --duration 0.2 --threads 1 --out "$work/straight.h5" \
    >"$work/straight.log" 2>&1 || { cat "$work/straight.log"; exit 1; }
"$py" "$root/tests/scripts/compare_runs.py" --ignore-meta run_id "$dir/run.h5" "$work/straight.h5"
"$py" - "$dir" <<'PY'
import json, os, sys
d = sys.argv[1]
info = json.load(open(os.path.join(d, "info.json")))
end = info["time_span"][1]
assert abs(end - 0.2) < 1e-3 and info["complete"], f"info.json: time_span {info['time_span']}, complete {info['complete']}"
assert not os.path.exists(os.path.join(d, "live-rrte.json")), "a stale live-rrte.json was kept"
for f in ("rrte.json", "si.json", "timeseries.json", "report.md", "plots/rrte-map.png"):
    p = os.path.join(d, f)
    assert os.path.getmtime(p) >= os.path.getmtime(os.path.join(d, "logs", "sim-resume.log")) - 1, f"{f} was not redone"
PY
rc=0
"$root/tools/run" --resume "$work" >"$work/bad.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL: --resume of a folder without run.h5: exit $rc, not 2"; exit 1; }
grep -q "not a tools/run folder" "$work/bad.log" || { cat "$work/bad.log"; exit 1; }
# SIM-ARGS drumbeat-sim refuses: exit 2, and the folder it did not make is kept as it was.
cp "$dir/run.h5" "$work/before.h5"
rc=0
"$root/tools/run" --resume "$dir" --set drum.no_such_key=1 >"$work/bad-args.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] || { cat "$work/bad-args.log"; echo "FAIL: refused SIM-ARGS: exit $rc, not 2"; exit 1; }
cmp -s "$dir/run.h5" "$work/before.h5" || { echo "FAIL: the refused resume changed run.h5"; exit 1; }
echo "tools_run_resume: ok"
