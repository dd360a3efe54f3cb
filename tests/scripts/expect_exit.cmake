# Runs CMD (a ;-list) and requires exit code RC and stderr matching MATCH (a CMake regex).
# cmake -DCMD="prog;arg;..." -DRC=3 -DMATCH="regex" -P expect_exit.cmake
# (Included by tests/scripts/CMakeLists.txt like every script here: it defines no tests.)
if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()
endif()
execute_process(COMMAND ${CMD} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
if(NOT _rc EQUAL ${RC})
  message(FATAL_ERROR "expected exit code ${RC}, got '${_rc}'; stderr: ${_err}")
endif()
if(NOT _err MATCHES "${MATCH}")
  message(FATAL_ERROR "stderr does not match '${MATCH}': ${_err}")
endif()
