#!/bin/sh
# Checkpoint, resume and branch of drumbeat-sim (docs/USER_GUIDE.md "Resume and branch",
# docs/HDF5_LAYOUT.md "Checkpoints"), against a run that was never interrupted, bit for bit.
# Usage: checkpoint_resume.sh PART SIM SCENE WORKDIR PYTHON COMPARE_PY
#   PART kill1, kill2: SIGKILL after a checkpoint at two simulated times, then --resume (1 and
#                2 threads; on 1 thread also a file with LZ4 columns)
#   PART in_checkpoint: SIGKILL inside checkpoints 1 to 3 and at a random wall time
#   PART stop:   SIGINT, then --resume; a finished run extended with --resume --duration
#   PART branch: --from --at with another speed: the start equals the parent's state, the
#                ledger closes; refused scene changes
#   PART bad:    refused resumes (no checkpoint, other schema version, a file held by another
#                writer, not a run file): exit 2, one line, the file unchanged
set -u
part=$1 sim=$2 scene=$3 work=$4 py=$5 compare=$6
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
bad=0
fail() {
    echo "FAIL: $*"
    bad=$((bad + 1))
}
run() { # run OUT THREADS DURATION [extra args...]: a run with checkpoints every 0.1 s
    out=$1 threads=$2 duration=$3
    shift 3
    OMP_NUM_THREADS=$threads "$sim" "$scene" --duration "$duration" --threads "$threads" \
        --set output.checkpoint_interval=0.1 --out "$out" "$@" >"$out.log" 2>&1
}
same() { # same REF FILE [compare args]: bit for bit but /meta run_id
    ref=$1 file=$2
    shift 2
    "$py" "$compare" "$ref" "$file" "$@" >"$file.cmp" 2>&1 || { fail "$file differs from $ref:"; cat "$file.cmp"; }
}
resume() { # resume FILE [args]: must succeed
    file=$1
    shift
    "$sim" --resume "$file" "$@" >"$file.resume.log" 2>&1 ||
        { fail "--resume $file $*: exit $?"; cat "$file.resume.log"; }
}
refused() { # refused FILE WHAT COMMAND...: exit 2, one line on stderr, FILE unchanged
    file=$1 what=$2
    shift 2
    before=$(md5sum "$file" | cut -d' ' -f1)
    "$@" >refused.out 2>refused.err
    rc=$?
    after=$(md5sum "$file" | cut -d' ' -f1)
    lines=$(wc -l <refused.err)
    [ "$rc" -eq 2 ] || fail "$what: exit $rc (want 2): $(cat refused.err)"
    [ "$lines" -eq 1 ] || fail "$what: $lines lines on stderr (want 1): $(cat refused.err)"
    [ "$before" = "$after" ] || fail "$what: $file changed"
    grep -q "error" refused.err || fail "$what: no error line"
    echo "refused ($what): $(cat refused.err)"
}

case $part in
kill1 | kill2)
    threads=${part#kill}
    run ref.h5 $threads 0.3 || fail "reference run ($threads threads)"
    times="0.15 0.25"
    [ "$threads" = 2 ] && times=0.25 # two threads on a shared machine: one kill is enough
    for t in $times; do
        f=kill_$t.h5
        DRUMBEAT_TEST_KILL_AT_TIME=$t run $f $threads 0.3
        [ $? -eq 137 ] || fail "$f: not killed"
        resume $f
        same ref.h5 $f
    done
    if [ "$threads" = 1 ]; then # LZ4 columns: the partial chunk is read back through the filter
        run ref_lz4.h5 1 0.3 --set output.compression=lz4 || fail "reference run (lz4)"
        DRUMBEAT_TEST_KILL_AT_TIME=0.25 run kill_lz4.h5 1 0.3 --set output.compression=lz4
        [ $? -eq 137 ] || fail "kill_lz4.h5: not killed"
        resume kill_lz4.h5
        same ref_lz4.h5 kill_lz4.h5
    fi
    ;;
in_checkpoint)
    run ref1.h5 1 0.3 || fail "reference run"
    for n in 2 3; do
        f=in_checkpoint_$n.h5
        DRUMBEAT_TEST_KILL_IN_CHECKPOINT=$n run $f 1 0.3
        [ $? -eq 137 ] || fail "$f: not killed"
        resume $f
        grep -q "checkpoint $((n - 1))," "$f.resume.log" ||
            fail "$f: not resumed from checkpoint $((n - 1)): $(grep resuming $f.resume.log)"
        same ref1.h5 $f
    done
    f=in_checkpoint_1.h5
    DRUMBEAT_TEST_KILL_IN_CHECKPOINT=1 run $f 1 0.3
    refused $f "killed in the first checkpoint" "$sim" --resume $f
    # A wall-clock kill at a random time: resumed from whatever checkpoint it left.
    f=random.h5
    run $f 1 0.3 &
    pid=$!
    sleep "$(awk 'BEGIN { srand(); printf "%.2f", 0.5 + rand() }')"
    kill -KILL $pid 2>/dev/null
    wait $pid
    if "$py" -c "import h5py,sys; sys.exit(0 if 'checkpoint' in h5py.File('$f','r') else 1)" 2>/dev/null; then
        resume $f
        same ref1.h5 $f
        echo "random kill: $(grep resuming $f.resume.log)"
    else
        echo "random kill: before the first checkpoint"
    fi
    ;;
stop)
    run ref.h5 1 0.3 || fail "reference run"
    f=stopped.h5
    run $f 1 0.3 &
    pid=$!
    sleep 0.8
    kill -INT $pid
    wait $pid
    rc=$?
    [ $rc -eq 1 ] || [ $rc -eq 0 ] || fail "$f: exit $rc after SIGINT"
    resume $f
    # The stop wrote one checkpoint more: /checkpoint differs, the run's data does not.
    same ref.h5 $f --groups events,frames,ledger,particles
    f=extended.h5
    run $f 1 0.2 || fail "0.2 s run"
    resume $f --duration 0.3
    same ref.h5 $f
    resume $f # a finished run resumed again: nothing to add
    same ref.h5 $f
    # A run that ends between frames (0.205 s, frames every 0.01 s) ends with a frame and a
    # ledger row of its end state; resumed to 0.3 s, that frame is dropped again.
    f=offgrid.h5
    run $f 1 0.205 || fail "0.205 s run"
    "$py" - <<PYEOF || fail "$f: no last frame and ledger row at the end"
import h5py, sys
f = h5py.File("$f", "r")
end = float(f["meta"].attrs["end_time"])
ok = abs(f["frames/time"][-1] - end) < 1e-12 and abs(f["ledger/time"][-1] - end) < 1e-12
ok = ok and abs(f["frames/time"][-2] - 0.2) < 1e-4 and f["events/time"][-1] <= end
print(f"end {end}, last frames {f['frames/time'][-2:]}")
sys.exit(0 if ok else 1)
PYEOF
    resume $f --duration 0.3
    # The end at 0.205 s wrote a checkpoint the 0.3-s run did not: /checkpoint differs.
    same ref.h5 $f --groups events,frames,ledger,particles
    ;;
branch)
    run parent.h5 1 0.4 || fail "parent run"
    f=branch.h5
    OMP_NUM_THREADS=1 "$sim" "$scene" --from parent.h5 --at 0.35 --set drum.speed_rpm=90 \
        --duration 0.2 --threads 1 --out $f >$f.log 2>&1 || { fail "branch: exit $?"; cat $f.log; }
    "$py" - <<PYEOF || fail "branch state or ledger"
import h5py, numpy as np, math, sys
p, b = h5py.File("parent.h5", "r"), h5py.File("$f", "r")
t0 = float(b["meta"].attrs["branch_time"])
k = int(np.argmin(abs(p["frames/time"][:] - t0)))
ok = True
def need(c, what):
    global ok
    if not c:
        print("branch:", what); ok = False
need(abs(p["frames/time"][k] - t0) < 1e-9 and abs(t0 - 0.3) < 1e-3, f"branch time {t0}")
need(np.array_equal(p["frames/position"][k], b["frames/position"][0]), "positions differ at the branch")
need(np.array_equal(p["frames/velocity"][k], b["frames/velocity"][0]), "velocities differ at the branch")
need(b["meta"].attrs["parent_run_id"] == p["meta"].attrs["run_id"], "parent_run_id")
need(abs(b["meta"].attrs["drum_speed"] - 90 * 2 * math.pi / 60) < 1e-12, "drum speed")
need(b["frames/time"][0] == 0.0, "the branch's clock starts at 0")
L = b["ledger"]
mech = lambda i: sum(float(L[c][i]) for c in ("kinetic", "rotational", "gravitational", "elastic"))
diss = lambda i: sum(float(L[c][i]) for c in ("dissipated_normal", "dissipated_tangential", "dissipated_rolling"))
work = float(L["drive_work"][-1] - L["drive_work"][0])
defect = work - (mech(-1) - mech(0)) - (diss(-1) - diss(0))
scale = max(abs(work), diss(-1) - diss(0))
print(f"branch ledger: work {work:.4g} J, defect {defect:.3g} J = {100 * abs(defect) / scale:.3f} %")
need(abs(defect) < 0.01 * scale, "ledger does not close to 1 %")
sys.exit(0 if ok else 1)
PYEOF
    # A kept checkpoint (every 0.2 s) outlives the two slots (0.3 and 0.4 s at the end): --at
    # 0.25 starts from the one kept at 0.2 s, the parent's state there.
    run kept.h5 1 0.4 --set output.checkpoint_keep_interval=0.2 || fail "kept run"
    OMP_NUM_THREADS=1 "$sim" "$scene" --from kept.h5 --at 0.25 --duration 0.05 --threads 1 \
        --out kept-branch.h5 >kept-branch.log 2>&1 || { fail "kept branch: exit $?"; cat kept-branch.log; }
    grep -q "kept for good" kept.h5.log || fail "the summary does not count the kept checkpoints"
    "$py" - <<PYEOF || fail "branch from a kept checkpoint"
import h5py, numpy as np, sys
p, b = h5py.File("kept.h5", "r"), h5py.File("kept-branch.h5", "r")
kept = sorted(int(n) for n in p["checkpoint/kept"])
t0 = float(b["meta"].attrs["branch_time"])
k = int(np.argmin(abs(p["frames/time"][:] - t0)))
ok = len(kept) == 2 and abs(t0 - 0.2) < 1e-3 and abs(p["frames/time"][k] - t0) < 1e-9
ok = ok and np.array_equal(p["frames/position"][k], b["frames/position"][0])
print(f"kept {kept}, branch time {t0}")
sys.exit(0 if ok else 1)
PYEOF
    # A repacked run keeps its checkpoints (those kept for good too) and a repacked branch its
    # parent: the repack branches as the original does.
    analyze=$(dirname "$sim")/drumbeat-analyze
    "$analyze" repack kept.h5 kept-lz4.h5 --compression lz4 >repack.log 2>&1 ||
        { fail "repack kept.h5: exit $?"; cat repack.log; }
    OMP_NUM_THREADS=1 "$sim" "$scene" --from kept-lz4.h5 --at 0.25 --duration 0.05 --threads 1 \
        --out kept-branch2.h5 >kept-branch2.log 2>&1 ||
        { fail "branch from the repacked run: exit $?"; cat kept-branch2.log; }
    same kept.h5 kept-lz4.h5 --groups checkpoint
    same kept-branch.h5 kept-branch2.h5 --except run_id --except parent_path
    "$analyze" repack branch.h5 branch-lz4.h5 --compression lz4 >repack2.log 2>&1 ||
        { fail "repack branch.h5: exit $?"; cat repack2.log; }
    "$py" -c "
import h5py, sys
a, b = h5py.File('branch.h5', 'r')['meta'].attrs, h5py.File('branch-lz4.h5', 'r')['meta'].attrs
keys = ('parent_run_id', 'parent_path', 'branch_time')
sys.exit(0 if all(k in b and a[k] == b[k] for k in keys) else 1)" || fail "the repacked branch lost its parent"
    # A checkpoint for 0.2 s is taken at the first step at or after 0.2 s: --at 0.2 takes it.
    OMP_NUM_THREADS=1 "$sim" "$scene" --from kept.h5 --at 0.2 --duration 0.02 --threads 1 \
        --out kept-at.h5 >kept-at.log 2>&1 || { fail "--at the kept time: exit $?"; cat kept-at.log; }
    "$py" -c "
import h5py, sys
t0 = float(h5py.File('kept-at.h5', 'r')['meta'].attrs['branch_time'])
print(f'--at 0.2: branch time {t0!r}')
sys.exit(0 if 0.2 <= t0 < 0.2 + 1e-4 else 1)" || fail "--at 0.2 did not take the checkpoint kept for 0.2 s"
    cp "$scene" wide.json
    "$py" -c "import json; d=json.load(open('wide.json')); d['drum']['diameter']=0.12; json.dump(d,open('wide.json','w'))"
    refused parent.h5 "drum diameter changed" "$sim" wide.json --from parent.h5 --out w.h5
    grep -q "/drum/diameter" refused.err || fail "the refusal does not name /drum/diameter"
    refused parent.h5 "fill changed" "$sim" "$scene" --from parent.h5 --set composition.fill_fraction=0.25 --out w.h5
    grep -q "/composition" refused.err || fail "the refusal does not name /composition"
    refused parent.h5 "no checkpoint before --at" "$sim" "$scene" --from parent.h5 --at 0.05 --out w.h5
    refused parent.h5 "--out is the parent" "$sim" "$scene" --from parent.h5 --out parent.h5
    [ ! -e w.h5 ] || fail "a refused branch left w.h5"
    ;;
bad)
    OMP_NUM_THREADS=1 "$sim" "$scene" --duration 0.1 --threads 1 --set output.checkpoint_interval=0 \
        --out none.h5 >none.log 2>&1 || fail "run without checkpoints"
    "$py" -c "import h5py,sys; sys.exit(1 if 'checkpoint' in h5py.File('none.h5','r') else 0)" ||
        fail "checkpoint_interval = 0 wrote /checkpoint"
    refused none.h5 "no checkpoint" "$sim" --resume none.h5
    run v2.h5 1 0.1 || fail "run"
    "$py" -c "import h5py,numpy as np; f=h5py.File('v2.h5','r+'); f['meta'].attrs['schema_version']=np.uint32(2)"
    refused v2.h5 "schema version 2" "$sim" --resume v2.h5
    echo "not HDF5" >text.h5
    refused text.h5 "not a run file" "$sim" --resume text.h5
    # A file another process is writing (HDF5's file lock).
    f=busy.h5
    OMP_NUM_THREADS=1 "$sim" "$scene" --duration 30 --threads 1 --set output.checkpoint_interval=0.05 \
        --out $f >$f.log 2>&1 &
    pid=$!
    i=0
    until "$py" -c "import h5py" 2>/dev/null && grep -q "" $f.log 2>/dev/null && [ -e $f ]; do
        i=$((i + 1)); [ $i -gt 200 ] && break; sleep 0.05
    done
    sleep 1
    "$sim" --resume $f >busy.out 2>busy.err
    rc=$?
    kill -TERM $pid 2>/dev/null
    wait $pid
    [ $rc -eq 2 ] || fail "resume of a file being written: exit $rc (want 2): $(cat busy.err)"
    [ "$(wc -l <busy.err)" -eq 1 ] || fail "resume of a file being written: $(cat busy.err)"
    echo "refused (held by another process): $(cat busy.err)"
    refused v2.h5 "--resume with a scene" "$sim" "$scene" --resume v2.h5
    run short.h5 1 0.2 || fail "run"
    refused short.h5 "--duration before the checkpoint" "$sim" --resume short.h5 --duration 0.1
    ;;
esac
echo "checkpoint_resume $part: $bad bad"
[ $bad -eq 0 ]
