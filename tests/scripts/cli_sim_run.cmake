# drumbeat-sim running a scene: an unwritable --out is refused at once (exit 2, one stderr line
# naming the path, before the drum is filled), and a tiny run exits 0 with a ledger closure line.
#
# Script mode (cmake -DSIM=... -DSCENE=... -DOUT=... -P cli_sim_run.cmake) is the checker.
if(CMAKE_SCRIPT_MODE_FILE)
  execute_process(COMMAND ${SIM} ${SCENE} --out ${OUT} RESULT_VARIABLE _rc
                  OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 2)
    message(FATAL_ERROR "expected exit code 2, got '${_rc}'; stderr: ${_err}")
  endif()
  string(STRIP "${_err}" _stripped)
  if(NOT _stripped MATCHES "^drumbeat-sim: error: cannot write the run file ${OUT}: [^\n]+$")
    message(FATAL_ERROR "expected one line naming ${OUT}, got: '${_err}'")
  endif()
  return()
endif()

add_test(NAME cli:sim-run:unwritable-out
         COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:drumbeat-sim>
                 -DSCENE=${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                 -DOUT=/nonexistent-dir/run.h5 -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(cli:sim-run:unwritable-out PROPERTIES LABELS "integration;cli" TIMEOUT 60)

add_test(NAME cli:sim-run:tiny-drum COMMAND $<TARGET_FILE:drumbeat-sim>
         ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json --duration 0.05)
set_tests_properties(cli:sim-run:tiny-drum PROPERTIES LABELS "integration;cli" TIMEOUT 120
  PASS_REGULAR_EXPRESSION "closure +[^\n]* % of the drive work")
