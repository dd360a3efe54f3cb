#!/bin/sh
# SIGKILL sweep of the real writers (docs/HDF5_LAYOUT.md "Crash safety"): kills the writer at each
# of the given times and checks what it leaves.
#
# Usage: kill_sweep.sh MODE SIM RECORD ANALYZE CHECK SCENE WORK T1 [T2 ...]
#   MODE sim     drumbeat-sim SCENE --threads 1 --duration 60 --out F is killed (60 s of simulated
#                time: far longer than the 5 s of wall time the last kill waits, on any machine)
#   MODE record  drumbeat-record --listen ipc://... --out F, receiving from drumbeat-sim --stream,
#                is killed (then the sender is killed too)
# Each time T (seconds) is counted from the moment F appears, i.e. from the start of the run
# (the writer creates F when the run begins, after settling); "start+T" counts from the start of
# the process instead and may kill before F exists. Kills run two at a time (they are timed
# against the clock, not the writers' progress).
#
# After each kill: F must exist (only a start+T kill may find none; a timed kill whose F never
# appears within 60 s fails), `drumbeat-analyze info F` must exit 0 and say "complete": false,
# and check_run_file (RunFileReader + HDF5 C API) must read every event, frame and ledger row it
# reports, find every column at least as long as the /meta counts and the times in order. Prints
# one line per kill and a summary; exit 1 if any kill left a bad file.
# KILL_SWEEP_COMPRESSION=NAME (environment) writes the run file with that compression
# (drumbeat-sim --set output.compression=NAME, drumbeat-record --compression NAME): a compressed
# file cut by a kill holds its last rows in /events_tail.
set -u
mode=$1 sim=$2 record=$3 analyze=$4 check=$5 scene=$6 work=$7
shift 7
zsim="" zrec=""
if [ -n "${KILL_SWEEP_COMPRESSION:-}" ]; then
    zsim="--set output.compression=$KILL_SWEEP_COMPRESSION"
    zrec="--compression $KILL_SWEEP_COMPRESSION"
fi
rm -rf "$work"
mkdir -p "$work"

# Waits (up to 60 s) until file $1 exists or process $2 has ended; 0 if the file exists.
wait_for_file() {
    i=0
    while [ ! -e "$1" ]; do
        kill -0 "$2" 2>/dev/null || return 1
        i=$((i + 1))
        [ "$i" -gt 6000 ] && return 1
        sleep 0.01
    done
    return 0
}

# One kill at time $1 in directory $2; writes "ok ..." or "FAIL ..." to $2/result.
one_kill() {
    t=$1 dir=$2
    mkdir -p "$dir"
    out=$dir/k.h5
    case $t in
    start+*) from_start=1; delay=${t#start+} ;;
    *) from_start=0; delay=$t ;;
    esac
    # The logs exist before the programs start: a grep on a log the background shell has not
    # yet created would find nothing and end a wait at once.
    : >"$dir/writer.log"
    : >"$dir/sender.log"
    sender=""
    if [ "$mode" = sim ]; then
        # shellcheck disable=SC2086 # $zsim: two words or none
        "$sim" "$scene" --threads 1 --duration 60 $zsim --out "$out" >"$dir/writer.log" 2>&1 &
        victim=$!
    else
        ep="ipc://$dir/s.ipc"
        # shellcheck disable=SC2086 # $zrec: two words or none
        "$record" --listen "$ep" --out "$out" --timeout 60 $zrec >"$dir/writer.log" 2>&1 &
        victim=$!
        i=0
        until grep -q "listening" "$dir/writer.log"; do
            i=$((i + 1))
            if [ "$i" -gt 2000 ] || ! kill -0 "$victim" 2>/dev/null; then
                echo "FAIL $t: drumbeat-record did not start listening" >"$dir/result"
                kill -9 "$victim" 2>/dev/null
                return
            fi
            sleep 0.01
        done
        "$sim" "$scene" --threads 1 --duration 60 --stream "$ep" >"$dir/sender.log" 2>&1 &
        sender=$!
    fi
    appeared=1
    if [ "$from_start" = 0 ]; then
        wait_for_file "$out" "$victim" || appeared=0
    fi
    sleep "$delay"
    kill -9 "$victim" 2>/dev/null
    wait "$victim" 2>/dev/null # (the shell's "Killed" notice)
    rc=$?
    if [ -n "$sender" ]; then
        kill -9 "$sender" 2>/dev/null
        wait "$sender" 2>/dev/null
    fi
    if [ "$rc" != 137 ]; then
        echo "FAIL $t: the writer was not killed by SIGKILL (exit $rc): $(tail -n 2 "$dir/writer.log")" \
            >"$dir/result"
        return
    fi
    if [ "$appeared" = 0 ]; then
        echo "FAIL $t: the run file never appeared: $(tail -n 2 "$dir/writer.log" "$dir/sender.log")" \
            >"$dir/result"
        return
    fi
    if [ ! -e "$out" ]; then
        if [ "$from_start" = 1 ]; then
            echo "ok $t: killed before the run file was created (no file)" >"$dir/result"
        else
            echo "FAIL $t: the run file vanished" >"$dir/result"
        fi
        return
    fi
    "$analyze" info "$out" >"$dir/info.json" 2>"$dir/info.err"
    arc=$?
    if [ "$arc" != 0 ]; then
        echo "FAIL $t: drumbeat-analyze info exit $arc: $(head -c 300 "$dir/info.err")" >"$dir/result"
        return
    fi
    if ! grep -q '"complete": *false' "$dir/info.json"; then
        echo "FAIL $t: info does not say \"complete\": false" >"$dir/result"
        return
    fi
    chk=$("$check" "$out" --no-generator --complete 0 2>&1)
    if [ $? != 0 ]; then
        echo "FAIL $t: $chk" | tr '\n' ' ' >"$dir/result"
        return
    fi
    echo "ok $t: ${chk#check_run_file: OK: }" >"$dir/result"
}

n=0
set -- "$@"
while [ $# -gt 0 ]; do
    one_kill "$1" "$work/kill_$n" &
    p1=$!
    p2=""
    if [ $# -gt 1 ]; then
        one_kill "$2" "$work/kill_$((n + 1))" &
        p2=$!
    fi
    wait $p1
    [ -n "$p2" ] && wait $p2
    if [ $# -gt 1 ]; then
        shift 2
        n=$((n + 2))
    else
        shift 1
        n=$((n + 1))
    fi
done

fails=0
for d in "$work"/kill_*; do
    line=$(cat "$d/result" 2>/dev/null || echo "FAIL: no result in $d")
    echo "kill_sweep $mode: $line"
    case $line in
    ok*) ;;
    *) fails=$((fails + 1)) ;;
    esac
done
if [ -n "${KILL_SWEEP_COMPRESSION:-}" ] && ! grep -q "with an event tail" "$work"/kill_*/result; then
    echo "kill_sweep $mode: no kill left a file with an event tail: the compression was not used"
    fails=$((fails + 1))
fi
echo "kill_sweep $mode: $n kills, $fails bad"
[ "$fails" = 0 ] || exit 1
rm -rf "$work"
exit 0
