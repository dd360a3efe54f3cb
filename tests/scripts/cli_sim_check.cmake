# drumbeat-sim --check on the shipped scenes (exit 0, the particle count line) and on bad input
# (exit 2 with one line "drumbeat-sim: error: <file>: <pointer>: <message>" on stderr first).
#
# Included by tests/scripts/CMakeLists.txt to register the tests; the same file, run with
# `cmake -DSIM=... -DSCENE=... -DPOINTER=... -DWORDS=... [-DSET=KEY=VALUE] -P cli_sim_check.cmake`,
# is the checker for the bad-input cases. Options of the checker: -DRUN=1 runs the scene instead
# of --check; -DDEEP=N first writes SCENE as N nested arrays (with -DDEEP_KEY=K: adds
# `--set K=<N nested arrays>` instead); -DEMPTY_OUT=1 adds `--out ""`;
# POINTER may be empty (an error about the whole file or an option), then the line reads
# "drumbeat-sim: error: <file>: <message>"; -DPREFIX=text replaces "<file>: <pointer>: ".
if(CMAKE_SCRIPT_MODE_FILE)
  if(DEFINED DEEP)
    string(REPEAT "[" ${DEEP} _open)
    string(REPEAT "]" ${DEEP} _close)
    if(DEFINED DEEP_KEY) # brackets cannot pass through a CMake list: the value is made here
      set(_deep_set --set "${DEEP_KEY}=${_open}${_close}")
    else()
      file(WRITE ${SCENE} "${_open}${_close}")
    endif()
  endif()
  set(_args ${SCENE})
  if(NOT RUN)
    list(APPEND _args --check)
  else()
    list(APPEND _args --threads 1)
  endif()
  foreach(_set IN LISTS SET)
    list(APPEND _args --set ${_set})
  endforeach()
  if(EMPTY_OUT)
    execute_process(COMMAND ${SIM} ${_args} --out "" RESULT_VARIABLE _rc OUTPUT_VARIABLE _out
                    ERROR_VARIABLE _err)
  else()
    execute_process(COMMAND ${SIM} ${_args} ${_deep_set} RESULT_VARIABLE _rc
                    OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  endif()
  if(NOT _rc EQUAL 2)
    message(FATAL_ERROR "expected exit code 2, got '${_rc}'; stderr: ${_err}")
  endif()
  string(REGEX MATCH "^[^\n]*" _first "${_err}")
  if(DEFINED PREFIX)
    set(_expected "drumbeat-sim: error: ${PREFIX}")
  elseif("${POINTER}" STREQUAL "")
    set(_expected "drumbeat-sim: error: ${SCENE}: ")
  else()
    set(_expected "drumbeat-sim: error: ${SCENE}: ${POINTER}: ")
  endif()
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

# Inputs at the edges (step, particle and memory limits, JSON depth, repeated keys, --set paths):
# each is one line at the key to change, exit 2 — never a crash, bad_alloc or library text.
set(_tiny ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json)
set(_edge_tests)
function(drumbeat_sim_edge name)
  cmake_parse_arguments(E "RUN;EMPTY_OUT" "SCENE;POINTER;WORDS;DEEP;DEEP_KEY;PREFIX" "SET" ${ARGN})
  if(NOT E_SCENE)
    set(E_SCENE ${_tiny})
  endif()
  set(_defs -DSIM=$<TARGET_FILE:drumbeat-sim> -DSCENE=${E_SCENE} "-DPOINTER=${E_POINTER}"
            "-DWORDS=${E_WORDS}" -DRUN=${E_RUN} -DEMPTY_OUT=${E_EMPTY_OUT})
  if(E_SET)
    string(REPLACE ";" "\\;" _set "${E_SET}")
    list(APPEND _defs "-DSET=${_set}")
  endif()
  if(E_DEEP)
    list(APPEND _defs -DDEEP=${E_DEEP})
  endif()
  if(E_DEEP_KEY)
    list(APPEND _defs -DDEEP_KEY=${E_DEEP_KEY})
  endif()
  if(E_PREFIX)
    list(APPEND _defs "-DPREFIX=${E_PREFIX}")
  endif()
  add_test(NAME cli:sim-edge:${name} COMMAND ${CMAKE_COMMAND} ${_defs} -P ${_self})
  set_tests_properties(cli:sim-edge:${name} PROPERTIES LABELS "integration;cli" TIMEOUT 60)
endfunction()

drumbeat_sim_edge(step-1e-21-check SET time.step=1e-21 POINTER /time/step
                  WORDS "allowed: at most 1e+12 steps, i.e. time.step >= 2e-13 s")
drumbeat_sim_edge(step-1e-24-run RUN SET time.step=1e-24 POINTER /time/step
                  WORDS "needs 2e+23 steps")
drumbeat_sim_edge(step-1e-300-run RUN SET time.step=1e-300 POINTER /time/step
                  WORDS "needs 2e+299 steps")
drumbeat_sim_edge(duration-1e300-check SET time.duration=1e300 POINTER /time/duration
                  WORDS "allowed: at most 1e+12 steps, i.e. time.duration <=")
drumbeat_sim_edge(deep-nesting-scene SCENE ${CMAKE_CURRENT_BINARY_DIR}/deep-nesting.json
                  DEEP 100000 WORDS "JSON nested 100000 levels deep")
drumbeat_sim_edge(deep-nesting-set DEEP 65 DEEP_KEY drum.diameter POINTER /drum/diameter
                  WORDS "JSON nested 65 levels deep (level 65 reached at line 1, column 65)")
drumbeat_sim_edge(duplicate-key SCENE ${_bad}/duplicate-key.json POINTER /drum/diameter
                  WORDS "duplicate key \"diameter\" in one object")
drumbeat_sim_edge(set-huge-index SET species.99999999999999999999.diameter=1
                  POINTER /species/99999999999999999999 WORDS "allowed: an index 0 to 1")
drumbeat_sim_edge(diameter-1e-5-check SET species.0.diameter=1e-5 POINTER /species/0/diameter
                  WORDS "gives 3.6e+10 particles at this fill; allowed: at most 100000000")
drumbeat_sim_edge(diameter-1e-5-run RUN SET species.0.diameter=1e-5 POINTER /species/0/diameter
                  WORDS "allowed: at most 100000000 particles")
drumbeat_sim_edge(diameter-1e-300-run RUN SET species.0.diameter=1e-300
                  POINTER /species/0/diameter WORDS "allowed: at most 100000000 particles")
drumbeat_sim_edge(drum-1e6-run RUN SET drum.diameter=1e6 POINTER /species/0/diameter
                  WORDS "allowed: at most 100000000 particles")
drumbeat_sim_edge(empty-out RUN EMPTY_OUT PREFIX "--out: empty file name" WORDS "allowed:")
# 2 x 2.6e7 particles need about 400 GiB (8 KiB each): refused on any machine with less.
cmake_host_system_information(RESULT _mem_mib QUERY TOTAL_PHYSICAL_MEMORY)
if(_mem_mib LESS 300000)
  drumbeat_sim_edge(memory-run RUN SET species.0.diameter=1.1e-4 species.1.diameter=1.1e-4
                    POINTER /composition/fill_fraction WORDS "GiB (8192 B each) but this machine")
endif()
