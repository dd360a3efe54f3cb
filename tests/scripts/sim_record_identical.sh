#!/bin/sh
# drumbeat-sim writing a run file directly (--out) and streaming the same run (--stream) to
# drumbeat-record must give files identical in every event, frame, ledger and particle dataset.
# Usage: sim_record_identical.sh SIM RECORD SCENE WORKDIR PYTHON COMPARE_PY
# LAUNCH (environment, optional): a launcher for drumbeat-sim, e.g. "mpiexec --oversubscribe -n 2"
# (the run on ranks streams from rank 0; the recorder checks the bye totals against what came).
set -eu
sim=$1 record=$2 scene=$3 work=$4 py=$5 compare=$6
rm -rf "$work"
mkdir -p "$work"
ep="ipc://$work/run.ipc"
"$record" --listen "$ep" --out "$work/recorded.h5" --timeout 60 2>"$work/record.log" &
rec=$!
i=0
until grep -q "listening" "$work/record.log" 2>/dev/null; do
    i=$((i + 1))
    if [ "$i" -gt 200 ]; then
        echo "drumbeat-record did not start listening" >&2
        kill "$rec" 2>/dev/null || true
        exit 1
    fi
    sleep 0.05
done
# shellcheck disable=SC2086
${LAUNCH:-} "$sim" "$scene" --out "$work/direct.h5" --stream "$ep" >"$work/sim.log" 2>&1 ||
    { cat "$work/sim.log" >&2; kill "$rec" 2>/dev/null || true; exit 1; }
if ! wait "$rec"; then
    echo "drumbeat-record failed:" >&2
    cat "$work/record.log" >&2
    exit 1
fi
"$py" "$compare" "$work/direct.h5" "$work/recorded.h5"
