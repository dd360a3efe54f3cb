# drumbeat-sim --stream into drumbeat-record when something goes wrong (docs/RECORDER_STREAMS.md
# "Recording a run"): the recorder's disk fills, the simulator is stopped by SIGTERM while its
# stream is blocked, a bind beyond loopback without --allow-remote. Checked with h5py.
#
# Included by tests/scripts/CMakeLists.txt to register the tests; the same file, run as
# `cmake -DMODE=... -DSIM=... -DREC=... -DSCENE=... -DPYTHON=... -DWORK=... -P recorder_stream.cmake`,
# is the driver of each case:
#   MODE=full     drumbeat-record writes to a full disk (an 8 MiB tmpfs when mount works, i.e. as
#                 root; else SKIPPED): it exits 2 with the writer's error (no crash at exit), its
#                 file opens with what was flushed (complete = 0), and the simulator stops within
#                 seconds (not after its 60 s send timeout), exit 2, its --out file saying why in
#                 /meta stop_reason
#   MODE=sigterm  drumbeat-sim streams to nobody (blocked at the high-water mark) and gets
#                 SIGTERM: the documented clean stop (exit 1, "stopped by signal 15", --out
#                 complete = 0 with stop_reason), not "send failed: Interrupted system call"
#   MODE=remote   drumbeat-sim --stream pub:tcp://0.0.0.0:* is refused (exit 2) without
#                 --allow-remote

if(CMAKE_SCRIPT_MODE_FILE)
  file(REMOVE_RECURSE ${WORK})
  file(MAKE_DIRECTORY ${WORK})
  # h5py check: FILE COMPLETE(0|1) MIN_EVENTS REASON_SUBSTRING(or -)
  set(_py [=[
import sys, h5py
path, complete, min_events, reason = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
with h5py.File(path, "r") as f:
    m = f["meta"].attrs
    got = int(m["complete"]); n = int(m["event_count"])
    why = m.get("stop_reason", b"")
    why = why.decode() if isinstance(why, bytes) else str(why)
    print(f"{path}: complete {got}, events {n}, stop_reason {why!r}")
    ok = got == complete and n >= min_events and (reason == "-" or reason in why)
    sys.exit(0 if ok else 1)
]=])
  file(WRITE ${WORK}/check.py "${_py}")

  if(MODE STREQUAL "full")
    set(_mnt ${WORK}/mnt)
    file(MAKE_DIRECTORY ${_mnt})
    execute_process(COMMAND mount -t tmpfs -o size=8m tmpfs ${_mnt}
                    RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT _rc EQUAL 0)
      message(STATUS "SKIPPED: cannot mount a tmpfs here (needs root)")
      return()
    endif()
    # $1 rec $2 sim $3 scene $4 work. The recorder's exit status and time go to rec.done.
    set(_sh [=[
( "$1" --listen "ipc://$4/rec.sock" --out "$4/mnt/run.h5" --timeout 30 2> "$4/rec.log"
  echo "rc=$? t=$(date +%s.%N)" > "$4/rec.done" ) &
n=0
while [ $n -lt 400 ] && ! grep -q "listening on" "$4/rec.log" 2>/dev/null; do
  sleep 0.025; n=$((n+1))
done
"$2" "$3" --threads 1 --duration 120 --out "$4/sim.h5" --stream "ipc://$4/rec.sock" \
    > "$4/sim.out" 2> "$4/sim.log"
src=$?
t1=$(date +%s.%N)
wait
echo "sim_rc=$src $(cat "$4/rec.done") sim_end=$t1"
]=])
    execute_process(COMMAND /bin/sh -c "${_sh}" driver ${REC} ${SIM} ${SCENE} ${WORK}
                    OUTPUT_VARIABLE _out TIMEOUT 240)
    execute_process(COMMAND ${PYTHON} ${WORK}/check.py ${_mnt}/run.h5 0 1 -
                    RESULT_VARIABLE _rec_file OUTPUT_VARIABLE _rec_chk ERROR_VARIABLE _rec_err)
    execute_process(COMMAND umount ${_mnt})
    execute_process(COMMAND ${PYTHON} ${WORK}/check.py ${WORK}/sim.h5 0 1
                            "the receiver closed the connection"
                    RESULT_VARIABLE _sim_file OUTPUT_VARIABLE _sim_chk ERROR_VARIABLE _sim_err)
    file(READ ${WORK}/rec.log _rec_log)
    file(READ ${WORK}/sim.log _sim_log)
    message(STATUS "${_out}\nrecorder:\n${_rec_log}\nsimulator:\n${_sim_log}\n"
                   "${_rec_chk}${_rec_err}${_sim_chk}${_sim_err}")
    string(REGEX MATCH "sim_rc=([0-9]+) rc=([0-9]+) t=([0-9.]+) sim_end=([0-9.]+)" _ "${_out}")
    set(_sim_rc ${CMAKE_MATCH_1})
    set(_rec_rc ${CMAKE_MATCH_2})
    # Seconds the simulator went on after the recorder had stopped (integer part is enough).
    string(REGEX MATCH "^[0-9]+" _rec_t "${CMAKE_MATCH_3}")
    string(REGEX MATCH "^[0-9]+" _sim_t "${CMAKE_MATCH_4}")
    math(EXPR _late "${_sim_t} - ${_rec_t}")
    if(NOT _rec_rc EQUAL 2 OR NOT _rec_log MATCHES "drumbeat-record: error: writing failed")
      message(FATAL_ERROR "drumbeat-record: expected exit 2 with 'error: writing failed', got "
                          "${_rec_rc}")
    endif()
    if(NOT _rec_file EQUAL 0)
      message(FATAL_ERROR "the recorder's file does not open with its flushed events, "
                          "complete = 0")
    endif()
    if(NOT _sim_rc EQUAL 2 OR NOT _sim_log MATCHES "the receiver closed the connection")
      message(FATAL_ERROR "drumbeat-sim: expected exit 2, 'the receiver closed the connection'; "
                          "got ${_sim_rc}")
    endif()
    if(_late GREATER 10)
      message(FATAL_ERROR "drumbeat-sim went on ${_late} s after the recorder stopped")
    endif()
    if(NOT _sim_file EQUAL 0)
      message(FATAL_ERROR "the simulator's --out file lacks complete = 0 with the stop_reason")
    endif()
  elseif(MODE STREQUAL "sigterm")
    # $1 sim $2 scene $3 work. Nobody listens on nobody.sock: the PUSH queues its high-water
    # mark, then blocks; the run is long (600 s) so that it is blocked when SIGTERM comes.
    set(_sh [=[
: > "$3/sim.log"
"$1" "$2" --threads 1 --duration 600 --out "$3/sim.h5" --stream "ipc://$3/nobody.sock" \
    > "$3/sim.out" 2> "$3/sim.log" &
pid=$!
n=0
while [ $n -lt 400 ] && ! grep -q "settling" "$3/sim.log"; do sleep 0.025; n=$((n+1)); done
sleep 6
t0=$(date +%s)
kill -s TERM $pid
wait $pid
rc=$?
echo "rc=$rc after=$(( $(date +%s) - t0 ))"
]=])
    execute_process(COMMAND /bin/sh -c "${_sh}" driver ${SIM} ${SCENE} ${WORK}
                    OUTPUT_VARIABLE _out TIMEOUT 120)
    file(READ ${WORK}/sim.log _log)
    execute_process(COMMAND ${PYTHON} ${WORK}/check.py ${WORK}/sim.h5 0 1 "stopped by signal 15"
                    RESULT_VARIABLE _file OUTPUT_VARIABLE _chk ERROR_VARIABLE _err)
    message(STATUS "${_out}\n${_log}\n${_chk}${_err}")
    string(REGEX MATCH "rc=([0-9]+) after=([0-9]+)" _ "${_out}")
    # 1: drumbeat-sim's documented exit code for a stop by a signal (128 + 15 accepted too).
    if(NOT (CMAKE_MATCH_1 EQUAL 1 OR CMAKE_MATCH_1 EQUAL 143) OR NOT _log MATCHES
       "stopped by signal 15" OR _log MATCHES "Interrupted system call")
      message(FATAL_ERROR "expected the clean stop by SIGTERM, got exit ${CMAKE_MATCH_1}")
    endif()
    if(CMAKE_MATCH_2 GREATER 5)
      message(FATAL_ERROR "the stop took ${CMAKE_MATCH_2} s")
    endif()
    if(NOT _file EQUAL 0)
      message(FATAL_ERROR "--out is not complete = 0 with stop_reason 'stopped by signal 15'")
    endif()
  elseif(MODE STREQUAL "remote")
    execute_process(COMMAND ${SIM} ${SCENE} --threads 1 --duration 0.05 --stream
                            pub:tcp://0.0.0.0:*
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err TIMEOUT 120)
    if(NOT _rc EQUAL 2 OR NOT _err MATCHES "--stream: 'tcp://0.0.0.0:\\*' is reachable from other"
       OR NOT _err MATCHES "--allow-remote")
      message(FATAL_ERROR "expected exit 2 naming --stream and --allow-remote; rc ${_rc}: ${_err}")
    endif()
  else()
    message(FATAL_ERROR "unknown MODE '${MODE}'")
  endif()
  file(REMOVE_RECURSE ${WORK})
  return()
endif()

# drumbeat-record is run as a process by tests/recorder/record_process_test.cpp (posix_spawn of
# ${CMAKE_BINARY_DIR}/bin/drumbeat-record): build it whenever the recorder suite is built.
if(TARGET drumbeat_recorder_tests AND TARGET drumbeat-record)
  add_dependencies(drumbeat_recorder_tests drumbeat-record)
endif()

if(TARGET drumbeat-sim AND TARGET drumbeat-record)
  set(_stream ${CMAKE_CURRENT_LIST_DIR}/recorder_stream.cmake)
  set(_stream_tests)
  foreach(_mode full sigterm remote)
    add_test(NAME recorder:integration:stream_${_mode}
             COMMAND ${CMAKE_COMMAND} -DMODE=${_mode} -DSIM=$<TARGET_FILE:drumbeat-sim>
                     -DREC=$<TARGET_FILE:drumbeat-record>
                     -DSCENE=${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                     -DPYTHON=${DRUMBEAT_PYTHON}
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/recorder_stream/${_mode} -P ${_stream})
    list(APPEND _stream_tests recorder:integration:stream_${_mode})
  endforeach()
  set_tests_properties(${_stream_tests} PROPERTIES LABELS "integration;recorder" TIMEOUT 300
                       SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()
