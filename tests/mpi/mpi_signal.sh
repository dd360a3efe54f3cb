#!/usr/bin/env bash
# SIGTERM stops every rank after the same step: exit code 1, one stop message (rank 0's) naming
# signal 15, the same reason in the run file, and a run file the analyzer reads as incomplete.
# TARGET mpirun: the signal goes to mpirun (which forwards it to every rank); rank1: to rank 1
# alone (rank 0's message names the signal the other rank got; it said "signal 0", its own).
# mpi_signal.sh MPIRUN SIM ANALYZE SCENE OUT TARGET
set -u
mpirun=$1 sim=$2 analyze=$3 scene=$4 out=$5 target=$6
rm -f "$out" "$out.log"
"$mpirun" --oversubscribe -n 2 "$sim" "$scene" --duration 50 --set time.settle_time=0 \
    --out "$out" >"$out.log" 2>&1 &
pid=$!
victim=""
for _ in $(seq 1 300); do # until the first frames are written and rank 1 runs (at most 30 s)
    if [ "$target" = mpirun ]; then
        victim=$pid
    else
        for p in $(pgrep -f -- "--out $out" 2>/dev/null); do
            tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1" &&
                victim=$p
        done
    fi
    [ -n "$victim" ] && [ -s "$out" ] && break
    sleep 0.1
done
if [ -z "$victim" ]; then
    kill -KILL "$pid"; echo "rank 1 not found"; cat "$out.log"; exit 1
fi
sleep 1
kill -TERM "$victim"
wait "$pid"
rc=$?
if [ "$rc" -ne 1 ]; then
    echo "expected exit code 1 after SIGTERM to $target, got $rc"; cat "$out.log"; exit 1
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
echo "mpi_signal ($target): ok"
