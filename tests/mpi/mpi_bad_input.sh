#!/bin/sh
# Bad input under mpirun: every rank refuses it with exit code 2, and the one line that says why
# comes from rank 0 only (not once per rank); so does the report of --check.
# Usage: mpi_bad_input.sh MPIRUN SIM SCENE
set -u
mpirun=$1 sim=$2 scene=$3
for args in "--set time.step=-1" "--threads 0" "$scene.missing"; do
    case "$args" in
        *.missing) cmd="$args" ;;
        *) cmd="$scene $args" ;;
    esac
    # shellcheck disable=SC2086
    err=$("$mpirun" --oversubscribe -n 2 "$sim" $cmd 2>&1 >/dev/null)
    rc=$?
    lines=$(printf '%s\n' "$err" | grep -c "^drumbeat-sim: error")
    if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ]; then
        echo "FAIL: drumbeat-sim $cmd on 2 ranks: exit $rc, $lines error lines (want 2 and 1):"
        printf '%s\n' "$err"
        exit 1
    fi
done
# a bad slab balance: refused on every rank, the one line names the key and the allowed values
err=$("$mpirun" --oversubscribe -n 2 "$sim" "$scene" --set 'decomposition={"balance": "time"}' 2>&1 >/dev/null)
rc=$?
lines=$(printf '%s\n' "$err" | grep -c '^drumbeat-sim: error: .*/decomposition/balance: .*allowed: count, work')
if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ]; then
    echo "FAIL: decomposition.balance = time on 2 ranks: exit $rc, $lines matching error lines (want 2 and 1):"
    printf '%s\n' "$err"
    exit 1
fi
one=$("$sim" "$scene" --check | grep -c "^particles")
two=$("$mpirun" --oversubscribe -n 2 "$sim" "$scene" --check | grep -c "^particles")
if [ "$one" -lt 1 ] || [ "$two" -ne "$one" ]; then
    echo "FAIL: --check on 2 ranks printed $two particle lines, one process $one"
    exit 1
fi
echo "mpi_bad_input: ok"
