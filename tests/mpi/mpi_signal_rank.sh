#!/usr/bin/env bash
# SIGTERM to one rank alone (not through mpirun) stops every rank after the same step: exit code
# 1, one stop message from rank 0 that names the signal the other rank got (it said "signal 0",
# rank 0's own), the same reason in the run file, and a run file the analyzer reads as incomplete.
# mpi_signal_rank.sh MPIRUN SIM ANALYZE SCENE OUT
set -u
mpirun=$1 sim=$2 analyze=$3 scene=$4 out=$5
rm -f "$out" "$out.log"
"$mpirun" --oversubscribe -n 2 "$sim" "$scene" --duration 50 --set time.settle_time=0 \
    --out "$out" >"$out.log" 2>&1 &
pid=$!
rank1=""
for _ in $(seq 1 300); do # until rank 1 runs and the first frames are written (at most 30 s)
    for p in $(pgrep -f -- "--out $out" 2>/dev/null); do
        tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1" && rank1=$p
    done
    [ -n "$rank1" ] && [ -s "$out" ] && break
    sleep 0.1
done
if [ -z "$rank1" ]; then
    kill -KILL "$pid"; echo "rank 1 not found"; cat "$out.log"; exit 1
fi
sleep 1
kill -TERM "$rank1"
wait "$pid"
rc=$?
if [ "$rc" -ne 1 ]; then
    echo "expected exit code 1 after SIGTERM to rank 1, got $rc"; cat "$out.log"; exit 1
fi
stops=$(grep -c '^drumbeat-sim: stopped by signal 15 at t = .*; everything up to there is written$' "$out.log")
if [ "$stops" -ne 1 ]; then
    echo "expected one stop message naming signal 15 (rank 0), got $stops"; cat "$out.log"; exit 1
fi
info=$("$analyze" info "$out" 2>/dev/null)
case "$info" in
*'"complete":false'*) ;;
*) echo "run file not marked incomplete: $info"; exit 1 ;;
esac
h5dump -a /meta/stop_reason "$out" 2>/dev/null | grep -q "stopped by signal 15" ||
    { echo "the run file's stop reason does not name signal 15"; h5dump -A -g /meta "$out" | grep -i -A3 reason; exit 1; }
echo "mpi_signal_rank: ok"
