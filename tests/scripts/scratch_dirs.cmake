# The scratch folders of the C++ tests (tests/support/scratch_dirs.hpp): a passing test case
# leaves none, a failing or crashing one keeps its folder and names it on stderr, and
# DRUMBEAT_KEEP_TEST_FILES=1 keeps the folder of a passing one.
#
# Script mode is the checker: cmake -DTESTS=<drumbeat_schema_tests> -P scratch_dirs.cmake
if(CMAKE_SCRIPT_MODE_FILE)
  # Runs the hidden test case of TAG (with ENV, a list of NAME=VALUE), sets the folder it printed.
  function(run_scratch tag env)
    execute_process(COMMAND ${CMAKE_COMMAND} -E env ${env} ${TESTS} "[${tag}]"
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
    if(NOT _out MATCHES "scratch folder: ([^\n]+)")
      message(FATAL_ERROR "[${tag}] printed no scratch folder: exit '${_rc}'\n${_out}\n${_err}")
    endif()
    set(_dir ${CMAKE_MATCH_1} PARENT_SCOPE)
    set(_rc ${_rc} PARENT_SCOPE)
    set(_err "${_err}" PARENT_SCOPE)
  endfunction()

  run_scratch(scratch-pass "DRUMBEAT_KEEP_TEST_FILES=")
  if(NOT _rc EQUAL 0 OR EXISTS ${_dir})
    message(FATAL_ERROR "a passing test: exit '${_rc}', its folder ${_dir} is left behind")
  endif()

  foreach(_tag scratch-fail scratch-crash)
    run_scratch(${_tag} "DRUMBEAT_KEEP_TEST_FILES=")
    set(_kept "kept the scratch folder of the failed test '[^']+': ${_dir}")
    if(_rc EQUAL 0 OR NOT EXISTS ${_dir}/left.txt OR NOT _err MATCHES "${_kept}")
      file(REMOVE_RECURSE ${_dir})
      message(FATAL_ERROR "[${_tag}]: exit '${_rc}', folder ${_dir} kept and named? stderr:\n${_err}")
    endif()
    file(REMOVE_RECURSE ${_dir})
  endforeach()

  run_scratch(scratch-pass "DRUMBEAT_KEEP_TEST_FILES=1")
  set(_kept "kept the scratch folder of the passed test '[^']+': ${_dir}")
  if(NOT _rc EQUAL 0 OR NOT EXISTS ${_dir}/left.txt OR NOT _err MATCHES "${_kept}")
    file(REMOVE_RECURSE ${_dir})
    message(FATAL_ERROR "DRUMBEAT_KEEP_TEST_FILES=1: exit '${_rc}', ${_dir} not kept? ${_err}")
  endif()
  file(REMOVE_RECURSE ${_dir})
  message(STATUS "scratch_dirs: ok")
  return()
endif()

add_test(NAME tests:unit:scratch-folders-removed-unless-failed
         COMMAND ${CMAKE_COMMAND} -DTESTS=$<TARGET_FILE:drumbeat_schema_tests>
                 -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(tests:unit:scratch-folders-removed-unless-failed PROPERTIES
  LABELS "unit;tests" TIMEOUT 60)
