# File-sink crash safety (docs/RECORDER.md "File sink"): fake_run writes a
# synthetic run through recorder::FileSink; check_run_file verifies what is left against the
# generator; check_xdmf.py (h5py) verifies the ParaView sidecar.
#
# Included by tests/scripts/CMakeLists.txt to build the programs and register the tests; the same
# file, run as `cmake -DMODE=... -DFAKE=... -DCHECK=... -DWORK=... [...] -P recorder_crash.cmake`,
# is the driver of each case:
#   MODE=kill      start, wait for FLUSHES flush lines (+ EXTRA s), SIGKILL; the file must open
#                  with >= the events of the last reported flush, all of them exact, complete = 0
#   MODE=prefix    like kill, but fake_run flushes explicitly every FLUSH_EVERY events and prints
#                  "flushing events=E" / "flushed events=E" around each flush: the file must hold
#                  exactly the last flushed E (or the E of a flush begun and not reported done)
#   MODE=signal    start, wait for one flush, send SIG (TERM|INT); clean close: exit 128+signal,
#                  "stopped by SIG... after N events", exactly N events in the file, complete = 0
#   MODE=finish    --events N to the end: exit 0, complete = 1, every event; then the XDMF check
#   MODE=unwritable  a path under a missing directory: exit 2, one error line naming the path
#   MODE=full      a full disk (a 1 MiB tmpfs when mount works, i.e. as root; else SKIPPED): exit
#                  1 with the writer's IoError, and the file, if it opens, is not complete

if(CMAKE_SCRIPT_MODE_FILE)
  file(REMOVE_RECURSE ${WORK})
  file(MAKE_DIRECTORY ${WORK})
  set(_file ${WORK}/run.h5)
  set(_log ${WORK}/fake_run.log)
  set(_common --seed 11 --particles 64 --events-per-frame 20000 --ids)

  if(MODE STREQUAL "kill" OR MODE STREQUAL "prefix" OR MODE STREQUAL "signal")
    set(_more "")
    if(MODE STREQUAL "prefix")
      set(_more "--flush-every ${FLUSH_EVERY}")
    endif()
    if(MODE STREQUAL "kill" OR MODE STREQUAL "prefix")
      set(_sig KILL)
    else()
      set(_sig ${SIG})
      set(FLUSHES 1)
      set(EXTRA 0.1)
    endif()
    # Positional: $1 fake_run, $2 file, $3 log, $4 flush lines to wait for, $5 extra sleep,
    # $6 signal, $7 flush interval (ms), $8 more fake_run options. Prints the exit status of
    # fake_run last. The log is created before fake_run starts: a grep on a log not yet opened by
    # the background shell printed nothing, the comparison failed and the wait ended at once (CI,
    # stop 13).
    set(_sh [=[
: > "$3"
"$1" "$2" --rate 2000000 --flush-ms "$7" --seed 11 --particles 64 --events-per-frame 20000 \
    --ids $8 >> "$3" 2>&1 &
pid=$!
n=0
while [ $n -lt 400 ]; do
  c=$(grep -c '^flush ' "$3" 2>/dev/null); [ "${c:-0}" -ge "$4" ] && break
  sleep 0.025; n=$((n+1))
done
sleep "$5"
kill -s "$6" $pid
wait $pid
echo "rc=$?"
]=])
    execute_process(COMMAND /bin/sh -c "${_sh}" driver ${FAKE} ${_file} ${_log} ${FLUSHES}
                            ${EXTRA} ${_sig} ${FLUSH_MS} "${_more}"
                    OUTPUT_VARIABLE _out TIMEOUT 60)
    file(READ ${_log} _log_text)
    message(STATUS "fake_run output:\n${_log_text}${_out}")
    file(STRINGS ${_log} _flushes REGEX "^flush ")
    list(LENGTH _flushes _n)
    if(_n LESS FLUSHES)
      message(FATAL_ERROR "fake_run reported ${_n} flushes, expected >= ${FLUSHES}")
    endif()
    if(MODE STREQUAL "kill" OR MODE STREQUAL "prefix")
      if(NOT _out MATCHES "rc=137")
        message(FATAL_ERROR "fake_run was not killed by SIGKILL: ${_out}")
      endif()
      list(GET _flushes -1 _last)
      string(REGEX MATCH "events=([0-9]+)" _ "${_last}")
      set(_check --min-events ${CMAKE_MATCH_1})
      if(MODE STREQUAL "prefix")
        file(STRINGS ${_log} _begun REGEX "^flushing events=")
        file(STRINGS ${_log} _done REGEX "^flushed events=")
        list(GET _done -1 _d)
        string(REGEX MATCH "[0-9]+" _allowed "${_d}")
        list(LENGTH _begun _nb)
        list(LENGTH _done _nd)
        if(_nb GREATER _nd)
          list(GET _begun -1 _b)
          string(REGEX MATCH "[0-9]+" _b "${_b}")
          set(_allowed "${_allowed},${_b}")
        endif()
        message(STATUS "the file must hold exactly ${_allowed} events")
        set(_check --events-one-of ${_allowed})
      endif()
    else()
      if(SIG STREQUAL "TERM")
        set(_rc 143)
      else()
        set(_rc 130)
      endif()
      if(NOT _out MATCHES "rc=${_rc}")
        message(FATAL_ERROR "fake_run did not exit with ${_rc} after SIG${SIG}: ${_out}")
      endif()
      string(REGEX MATCH "fake_run: stopped by SIG${SIG} at t = [^ ]+ s after ([0-9]+) events"
             _line "${_log_text}")
      if(NOT _line)
        message(FATAL_ERROR "no 'stopped by SIG${SIG} at t = ... after N events' line")
      endif()
      set(_check --exact-events ${CMAKE_MATCH_1})
    endif()
    execute_process(COMMAND ${CHECK} ${_file} ${_common} ${_check} --complete 0
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _chk)
    message(STATUS "${_chk}")
    if(NOT _rc EQUAL 0)
      message(FATAL_ERROR "check_run_file failed")
    endif()
  elseif(MODE STREQUAL "finish")
    execute_process(COMMAND ${FAKE} ${_file} ${_common} --events 130000 --rate 0
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
    if(NOT _rc EQUAL 0 OR NOT _out MATCHES "finished: 130000 events")
      message(FATAL_ERROR "fake_run: rc ${_rc}: ${_out}${_err}")
    endif()
    execute_process(COMMAND ${CHECK} ${_file} ${_common} --exact-events 130000 --complete 1
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _chk)
    message(STATUS "${_chk}")
    if(NOT _rc EQUAL 0)
      message(FATAL_ERROR "check_run_file failed")
    endif()
    execute_process(COMMAND ${PYTHON} ${XDMF_CHECK} ${WORK}/run.xmf
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _chk ERROR_VARIABLE _err)
    message(STATUS "${_chk}${_err}")
    if(NOT _rc EQUAL 0)
      message(FATAL_ERROR "check_xdmf.py failed")
    endif()
  elseif(MODE STREQUAL "unwritable")
    set(_bad ${WORK}/no-such-dir/run.h5)
    execute_process(COMMAND ${FAKE} ${_bad} --events 10
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
    string(FIND "${_err}" "fake_run: error: " _at)
    string(FIND "${_err}" "${_bad}" _named)
    if(NOT _rc EQUAL 2 OR NOT _at EQUAL 0 OR _named EQUAL -1 OR EXISTS ${_bad})
      message(FATAL_ERROR "expected exit 2 and an error naming ${_bad}; rc ${_rc}: ${_err}")
    endif()
  elseif(MODE STREQUAL "full")
    set(_mnt ${WORK}/tmpfs)
    file(MAKE_DIRECTORY ${_mnt})
    execute_process(COMMAND mount -t tmpfs -o size=1m tmpfs ${_mnt}
                    RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT _rc EQUAL 0)
      message(STATUS "SKIPPED: cannot mount a tmpfs here (needs root); the RLIMIT_FSIZE case "
                     "in drumbeat_recorder_tests covers a full disk")
      return()
    endif()
    execute_process(COMMAND ${FAKE} ${_mnt}/run.h5 ${_common} --events 2000000 --rate 0
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
    execute_process(COMMAND ${CHECK} ${_mnt}/run.h5 --complete 0 --may-not-open --flag-only
                    RESULT_VARIABLE _crc OUTPUT_VARIABLE _chk)
    execute_process(COMMAND umount ${_mnt})
    message(STATUS "fake_run rc ${_rc}: ${_err}\n${_chk}")
    if(NOT _rc EQUAL 1 OR NOT _err MATCHES "writer thread failed")
      message(FATAL_ERROR "expected exit 1 with the writer thread's IoError")
    endif()
    if(NOT _crc EQUAL 0)
      message(FATAL_ERROR "the file on the full disk is marked complete")
    endif()
  else()
    message(FATAL_ERROR "unknown MODE '${MODE}'")
  endif()
  file(REMOVE_RECURSE ${WORK})
  return()
endif()

add_executable(drumbeat_fake_run ${CMAKE_CURRENT_LIST_DIR}/fake_run.cpp)
target_link_libraries(drumbeat_fake_run PRIVATE drumbeat::recorder drumbeat_warnings)
add_executable(drumbeat_check_run_file ${CMAKE_CURRENT_LIST_DIR}/check_run_file.cpp)
target_link_libraries(drumbeat_check_run_file PRIVATE drumbeat::schema HDF5::HDF5
                                                      drumbeat_warnings)

set(_crash ${CMAKE_CURRENT_LIST_DIR}/recorder_crash.cmake)
set(_crash_args -DFAKE=$<TARGET_FILE:drumbeat_fake_run>
                -DCHECK=$<TARGET_FILE:drumbeat_check_run_file>)
set(_crash_dir ${CMAKE_CURRENT_BINARY_DIR}/recorder_crash)
set(_crash_tests)
# Five SIGKILLs at 300 ms flushes, after 2..4 flushes and at offsets spread over the interval
# (mid-chunk writes), and one at the default 1 s interval.
foreach(_case "1;2;0;300" "2;2;0.07;300" "3;3;0.13;300" "4;3;0.19;300" "5;4;0.26;300"
              "default;2;0.4;1000")
  list(GET _case 0 _id)
  list(GET _case 1 _flushes)
  list(GET _case 2 _extra)
  list(GET _case 3 _ms)
  add_test(NAME recorder:integration:file_sink_sigkill_${_id}
           COMMAND ${CMAKE_COMMAND} -DMODE=kill ${_crash_args} -DFLUSHES=${_flushes}
                   -DEXTRA=${_extra} -DFLUSH_MS=${_ms} -DWORK=${_crash_dir}/kill_${_id}
                   -P ${_crash})
  list(APPEND _crash_tests recorder:integration:file_sink_sigkill_${_id})
endforeach()
# Exactly the flushed prefix: explicit flushes every 50,000 events (40 per second at 2 M events/s),
# SIGKILL after 3..30 flushes at offsets within the 25 ms between two of them.
foreach(_case "1;3;0" "2;5;0.005" "3;8;0.011" "4;12;0.017" "5;20;0.021" "6;30;0.003")
  list(GET _case 0 _id)
  list(GET _case 1 _flushes)
  list(GET _case 2 _extra)
  add_test(NAME recorder:integration:file_sink_sigkill_prefix_${_id}
           COMMAND ${CMAKE_COMMAND} -DMODE=prefix ${_crash_args} -DFLUSHES=${_flushes}
                   -DEXTRA=${_extra} -DFLUSH_MS=1000 -DFLUSH_EVERY=50000
                   -DWORK=${_crash_dir}/prefix_${_id} -P ${_crash})
  list(APPEND _crash_tests recorder:integration:file_sink_sigkill_prefix_${_id})
endforeach()
foreach(_sig TERM INT)
  add_test(NAME recorder:integration:file_sink_sig${_sig}
           COMMAND ${CMAKE_COMMAND} -DMODE=signal ${_crash_args} -DSIG=${_sig} -DFLUSH_MS=300
                   -DWORK=${_crash_dir}/sig_${_sig} -P ${_crash})
  list(APPEND _crash_tests recorder:integration:file_sink_sig${_sig})
endforeach()
add_test(NAME recorder:integration:file_sink_finish_xdmf
         COMMAND ${CMAKE_COMMAND} -DMODE=finish ${_crash_args} -DPYTHON=${DRUMBEAT_PYTHON}
                 -DXDMF_CHECK=${CMAKE_CURRENT_LIST_DIR}/check_xdmf.py
                 -DWORK=${_crash_dir}/finish -P ${_crash})
add_test(NAME recorder:integration:file_sink_unwritable
         COMMAND ${CMAKE_COMMAND} -DMODE=unwritable ${_crash_args}
                 -DWORK=${_crash_dir}/unwritable -P ${_crash})
add_test(NAME recorder:integration:file_sink_full_disk
         COMMAND ${CMAKE_COMMAND} -DMODE=full ${_crash_args} -DWORK=${_crash_dir}/full
                 -P ${_crash})
list(APPEND _crash_tests recorder:integration:file_sink_finish_xdmf
     recorder:integration:file_sink_unwritable recorder:integration:file_sink_full_disk)
set_tests_properties(${_crash_tests} PROPERTIES LABELS "integration;recorder" TIMEOUT 120)
set_tests_properties(recorder:integration:file_sink_full_disk PROPERTIES
                     SKIP_REGULAR_EXPRESSION "SKIPPED:")
