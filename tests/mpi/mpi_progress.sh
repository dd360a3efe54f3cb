#!/bin/sh
# The progress line of a run on 2 ranks counts the events of every rank: its last line's
# events per step (events/s over steps/s, both since the start of rotation) equals the run's
# (the summary's events over its steps) within 2 % (the printed rounding); rank 0's events
# alone are about half. Also: --progress-every 0 writes a line at every frame into a log.
# Usage: mpi_progress.sh MPIRUN SIM SCENE DIR
set -u
mpirun=$1 sim=$2 scene=$3 dir=$4
mkdir -p "$dir" && cd "$dir" || exit 1
"$mpirun" --oversubscribe -n 2 "$sim" "$scene" --duration 0.05 --set time.settle_time=0.01 \
    --threads 1 --progress-every 0 --out progress.h5 >out.log 2>err.log
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: exit $rc"; cat err.log; exit 1; }
lines=$(grep -c "^progress: " err.log)
[ "$lines" -ge 4 ] || { echo "FAIL: $lines progress lines with --progress-every 0 (want one per frame)"; cat err.log; exit 1; }
last=$(grep "^progress: " err.log | tail -1)
events_s=$(printf '%s\n' "$last" | sed -n 's/.*  \([0-9.e+]*\) events\/s.*/\1/p')
steps_s=$(printf '%s\n' "$last" | sed -n 's/.*s  \([0-9.]*\) steps\/s.*/\1/p')
events=$(sed -n 's/^events  *\([0-9]*\) .*/\1/p' out.log)
steps=$(sed -n 's/^simulated .* in \([0-9]*\) steps.*/\1/p' out.log)
awk -v es="$events_s" -v ss="$steps_s" -v e="$events" -v s="$steps" 'BEGIN {
    if (es == "" || ss == "" || e == "" || s == "" || ss == 0 || e == 0) { print "FAIL: unparsed"; exit 1 }
    r = (es / ss) / (e / s)
    printf "progress events per step %.4g, run %.4g: ratio %.3f\n", es / ss, e / s, r
    if (r < 0.98 || r > 1.02) { print "FAIL: the progress line does not count every rank"; exit 1 }
    print "mpi_progress: ok" }' || { echo "$last"; exit 1; }
