#!/bin/sh
# A compressed run file cut by a kill, read with h5py (check_event_tail.py) and by drumbeat
# (`drumbeat-analyze info`): drumbeat-sim SCENE --set output.compression=lz4 is SIGKILLed
# KILL_AT seconds after its run file appears; both readers must agree on every event.
# Usage: event_tail_h5py.sh SIM ANALYZE PYTHON CHECK_PY SCENE WORK KILL_AT
set -u
sim=$1 analyze=$2 python=$3 check=$4 scene=$5 work=$6 kill_at=$7
rm -rf "$work"
mkdir -p "$work"
out=$work/run.h5
"$sim" "$scene" --threads 1 --duration 60 --set output.compression=lz4 --out "$out" \
    >"$work/sim.log" 2>&1 &
pid=$!
i=0
while [ ! -e "$out" ]; do
    i=$((i + 1))
    if [ "$i" -gt 6000 ] || ! kill -0 "$pid" 2>/dev/null; then
        echo "FAIL: the run file never appeared: $(tail -n 2 "$work/sim.log")"
        kill -9 "$pid" 2>/dev/null
        exit 1
    fi
    sleep 0.01
done
sleep "$kill_at"
kill -9 "$pid"
wait "$pid" 2>/dev/null
"$analyze" info "$out" >"$work/info.json" || { echo "FAIL: drumbeat-analyze info"; exit 1; }
"$python" "$check" "$out" "$work/info.json" || exit 1
rm -rf "$work"
