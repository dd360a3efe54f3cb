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

# The step on two threads (force_account.hpp) closes its ledger like one thread.
add_test(NAME cli:sim-run:tiny-drum-2-threads COMMAND $<TARGET_FILE:drumbeat-sim>
         ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json --duration 0.05 --threads 2)
# One step of the charge falling from the fill: nothing driven or dissipated yet, so the
# closure has nothing to be a percentage of (it printed 1.6e+291 % of the drive work).
add_test(NAME cli:sim-run:closure-before-contact COMMAND $<TARGET_FILE:drumbeat-sim>
         ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json --duration 1e-5
         --set time.settle_time=0)
set_tests_properties(cli:sim-run:closure-before-contact PROPERTIES LABELS "integration;cli"
  TIMEOUT 120 PASS_REGULAR_EXPRESSION "closure +[^\n]* J \\(no drive work or dissipation yet")
# Tests of several threads hold two of ctest's slots (PROCESSORS 2): two such runs beside each
# other on two cores spend their time spinning at each other's barriers (docs/PERFORMANCE.md,
# "Several runs on the same cores").
set_tests_properties(cli:sim-run:tiny-drum-2-threads PROPERTIES LABELS "integration;cli"
  PROCESSORS 2 TIMEOUT 120 PASS_REGULAR_EXPRESSION "\\(2 threads\\)[^$]*closure +[^\n]* % of the drive work")
# Shares balanced by time (--balance time): the ledger still closes, the summary says the run
# is not bit-for-bit reproducible; an unknown balance is refused.
add_test(NAME cli:sim-run:tiny-drum-balance-time COMMAND $<TARGET_FILE:drumbeat-sim>
         ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json --duration 0.05 --threads 2
         --balance time)
set_tests_properties(cli:sim-run:tiny-drum-balance-time PROPERTIES LABELS "integration;cli"
  PROCESSORS 2 TIMEOUT 120
  PASS_REGULAR_EXPRESSION "\\(2 threads, shares balanced by time: not bit-for-bit reproducible\\)[^$]*closure +[^\n]* % of the drive work")
add_test(NAME cli:sim-run:bad-balance
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json;--balance;even"
                 -DRC=2 "-DMATCH=--balance: even not in {fixed,time}"
                 -P ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake)
# More threads than OMP_THREAD_LIMIT: OpenMP would start fewer and leave shares of the step
# undone (omp_team.hpp); refused before the drum is filled.
add_test(NAME cli:sim-run:threads-over-limit
         COMMAND ${CMAKE_COMMAND} -E env OMP_THREAD_LIMIT=1 ${CMAKE_COMMAND}
                 "-DCMD=$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json;--threads;2"
                 -DRC=2 "-DMATCH=threads: 2 threads asked, but OpenMP allows at most 1 \\(OMP_THREAD_LIMIT\\)"
                 -P ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake)
add_test(NAME cli:sim-run:bad-threads
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json;--threads;0"
                 -DRC=2 "-DMATCH=--threads: Value 0 not in range 1 to 1024"
                 -P ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake)
add_test(NAME cli:sim-run:progress-every-nan
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json;--progress-every;nan"
                 -DRC=2 "-DMATCH=--progress-every: value nan is not a finite number"
                 -P ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake)

# Where the methods fail (docs/VALIDATION.md, "Failure cases"): the stability guard stops the
# run with exit code 3 and says what to change.
# A time step of 2 T_R: the tiny drum's contacts overshoot while settling (1 T_R still runs).
add_test(NAME cli:sim-run:guard-large-step
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json;--set;time.step=1.03e-4"
                 -DRC=3 "-DMATCH=stopped by the stability guard while settling: simulation unstable at t = [^\n]* overlap of particle[^\n]*raise the stiffness[^\n]* or lower /time/step \\(set explicitly in this scene\\)"
                 -P ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake)
# G = 1e7 Pa in the study drum: the soft acrylic wall lets a bead overlap it by > 5 % of its radius.
add_test(NAME cli:sim-run:guard-too-soft
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/scenes/study-small.json;--set;stiffness.shear_modulus=1e7;--duration;0.1"
                 -DRC=3 "-DMATCH=stopped by the stability guard[^\n]*with the drum wall is [^\n]*% of its radius \\(limit 5.00 %\\); raise the stiffness"
                 -P ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake)
set_tests_properties(cli:sim-run:guard-large-step cli:sim-run:guard-too-soft
                     PROPERTIES LABELS "integration;cli" TIMEOUT 120)
