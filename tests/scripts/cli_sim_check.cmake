# drumbeat-sim --check on the shipped scenes (exit 0, the particle count line) and on bad input
# (exit 2 with one line "drumbeat-sim: error: <file>: <pointer>: <message>" on stderr first).
#
# Included by tests/scripts/CMakeLists.txt to register the tests; the same file, run with
# `cmake -DSIM=... -DSCENE=... -DPOINTER=... -DWORDS=... [-DSET=KEY=VALUE] -P cli_sim_check.cmake`,
# is the checker for the bad-input cases.

if(CMAKE_SCRIPT_MODE_FILE)
  set(_args ${SCENE} --check)
  if(DEFINED SET)
    list(APPEND _args --set ${SET})
  endif()
  execute_process(COMMAND ${SIM} ${_args} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out
                  ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 2)
    message(FATAL_ERROR "expected exit code 2, got '${_rc}'; stderr: ${_err}")
  endif()
  string(REGEX MATCH "^[^\n]*" _first "${_err}")
  set(_expected "drumbeat-sim: error: ${SCENE}: ${POINTER}: ")
  string(FIND "${_first}" "${_expected}" _at)
  if(NOT _at EQUAL 0)
    message(FATAL_ERROR "first stderr line does not start with '${_expected}': '${_first}'")
  endif()
  string(FIND "${_first}" "${WORDS}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "first stderr line lacks '${WORDS}': '${_first}'")
  endif()
  string(STRIP "${_err}" _stripped)
  if(NOT _stripped STREQUAL _first)
    message(FATAL_ERROR "stderr has more than one line: '${_err}'")
  endif()
  return()
endif()

set(_scenes ${PROJECT_SOURCE_DIR}/scenes)
foreach(_case "paper-F10-n40;15000" "paper-F10-n80;15000" "paper-F20-n40;30000"
              "paper-F20-n80;30000" "demo;1875")
  list(GET _case 0 _name)
  list(GET _case 1 _count)
  add_test(NAME cli:sim-check:${_name}
           COMMAND $<TARGET_FILE:drumbeat-sim> ${_scenes}/${_name}.json --check)
  set_tests_properties(cli:sim-check:${_name} PROPERTIES
    LABELS "integration;cli" TIMEOUT 60
    PASS_REGULAR_EXPRESSION "particles total: ${_count} \\("
    FAIL_REGULAR_EXPRESSION "drumbeat-sim: error")
endforeach()

set(_bad ${PROJECT_SOURCE_DIR}/tests/scenes/bad)
set(_self ${CMAKE_CURRENT_LIST_DIR}/cli_sim_check.cmake)
add_test(NAME cli:sim-check:bad-diameter
         COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:drumbeat-sim>
                 -DSCENE=${_bad}/negative-diameter.json -DPOINTER=/species/0/diameter
                 "-DWORDS=allowed: > 0 m" -P ${_self})
add_test(NAME cli:sim-check:bad-set
         COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:drumbeat-sim>
                 -DSCENE=${_scenes}/demo.json -DPOINTER=/drum/speed_rpm
                 -DSET=drum.speed_rpm=-5 "-DWORDS=allowed: >= 0 rev/min" -P ${_self})
add_test(NAME cli:sim-check:bad-unknown-set-key
         COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:drumbeat-sim>
                 -DSCENE=${_scenes}/demo.json -DPOINTER=/drum/speed
                 -DSET=drum.speed=80 "-DWORDS=did you mean" -P ${_self})
set_tests_properties(cli:sim-check:bad-diameter cli:sim-check:bad-set
                     cli:sim-check:bad-unknown-set-key PROPERTIES
  LABELS "integration;cli" TIMEOUT 60)
