# SIGKILL sweep of drumbeat-sim --out and drumbeat-record (kill_sweep.sh; docs/HDF5_LAYOUT.md
# "Crash safety"): 36 kills of each, 34 from the moment the run file appears (the run begins) to
# 5 s after it, dense in the first second, and 2 counted from the process start (before the file
# exists: no file, or one that opens).
# Spread over eight ctest entries (ctest -j runs them side by side); each entry runs two kills
# at a time, so it lasts about half the sum of its times plus start-up.
set(_sweep_times
    "0 0.15 0.4 0.7 1.0 1.6 2.5 3.5 4.7"
    "0.02 0.2 0.45 0.8 1.2 1.8 2.75 3.75 5.0"
    "0.05 0.25 0.5 0.9 1.4 2.0 3.0 4.0 start+0.05"
    "0.1 0.3 0.6 0.95 1.5 2.25 3.25 4.4 start+0.5")
set(_sweep_tests)
foreach(_mode sim record)
  set(_k 0)
  foreach(_times IN LISTS _sweep_times)
    separate_arguments(_times UNIX_COMMAND "${_times}")
    set(_name scripts:integration:kill_sweep_${_mode}_${_k})
    add_test(NAME ${_name}
             COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/kill_sweep.sh ${_mode}
                     $<TARGET_FILE:drumbeat-sim> $<TARGET_FILE:drumbeat-record>
                     $<TARGET_FILE:drumbeat-analyze> $<TARGET_FILE:drumbeat_check_run_file>
                     ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                     ${CMAKE_CURRENT_BINARY_DIR}/kill_sweep/${_mode}_${_k} ${_times})
    list(APPEND _sweep_tests ${_name})
    math(EXPR _k "${_k} + 1")
  endforeach()
endforeach()
# The same kills with an LZ4 run file (its last rows in /events_tail, docs/HDF5_LAYOUT.md
# "Compressed files written live"): two entries of each mode, 18 kills each.
foreach(_mode sim record)
  foreach(_k 0 1)
    list(GET _sweep_times ${_k} _times)
    separate_arguments(_times UNIX_COMMAND "${_times}")
    set(_name scripts:integration:kill_sweep_lz4_${_mode}_${_k})
    add_test(NAME ${_name}
             COMMAND ${CMAKE_COMMAND} -E env KILL_SWEEP_COMPRESSION=lz4
                     sh ${CMAKE_CURRENT_LIST_DIR}/kill_sweep.sh ${_mode}
                     $<TARGET_FILE:drumbeat-sim> $<TARGET_FILE:drumbeat-record>
                     $<TARGET_FILE:drumbeat-analyze> $<TARGET_FILE:drumbeat_check_run_file>
                     ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                     ${CMAKE_CURRENT_BINARY_DIR}/kill_sweep/lz4_${_mode}_${_k} ${_times})
    list(APPEND _sweep_tests ${_name})
  endforeach()
endforeach()
set_tests_properties(${_sweep_tests} PROPERTIES LABELS "integration;recorder" TIMEOUT 120
                     PASS_REGULAR_EXPRESSION "kill_sweep [a-z]+: [0-9]+ kills, 0 bad")

# A killed LZ4 run file read with h5py alone (docs/HDF5_LAYOUT.md "Compressed files written
# live") agrees with RunFileReader on every event.
add_test(NAME scripts:integration:event_tail_h5py
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/event_tail_h5py.sh $<TARGET_FILE:drumbeat-sim>
                 $<TARGET_FILE:drumbeat-analyze> ${DRUMBEAT_PYTHON}
                 ${CMAKE_CURRENT_LIST_DIR}/check_event_tail.py
                 ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                 ${CMAKE_CURRENT_BINARY_DIR}/event_tail_h5py 4)
set_tests_properties(scripts:integration:event_tail_h5py PROPERTIES
                     LABELS "integration;schema" TIMEOUT 120
                     PASS_REGULAR_EXPRESSION "check_event_tail: OK")
