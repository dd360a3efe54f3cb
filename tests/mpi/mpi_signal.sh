#!/usr/bin/env bash
# SIGTERM to mpirun stops every rank after the same step: exit code 1, one stop message (rank
# 0's), and a run file the analyzer reads as incomplete.
# mpi_signal.sh MPIRUN SIM ANALYZE SCENE OUT
set -u
mpirun=$1 sim=$2 analyze=$3 scene=$4 out=$5
rm -f "$out" "$out.log"
"$mpirun" --oversubscribe -n 2 "$sim" "$scene" --duration 50 --set time.settle_time=0 \
    --out "$out" >"$out.log" 2>&1 &
pid=$!
for _ in $(seq 1 300); do # until the first frames are written (at most 30 s)
    [ -s "$out" ] && break
    sleep 0.1
done
sleep 2
kill -TERM "$pid"
wait "$pid"
rc=$?
if [ "$rc" -ne 1 ]; then
    echo "expected exit code 1 after SIGTERM, got $rc"; cat "$out.log"; exit 1
fi
stops=$(grep -c '^drumbeat-sim: stopped by signal 15 at t = .*; everything up to there is written$' "$out.log")
if [ "$stops" -ne 1 ]; then
    echo "expected one stop message (rank 0), got $stops"; cat "$out.log"; exit 1
fi
info=$("$analyze" info "$out" 2>/dev/null)
case "$info" in
*'"complete":false'*) ;;
*) echo "run file not marked incomplete: $info"; exit 1 ;;
esac
