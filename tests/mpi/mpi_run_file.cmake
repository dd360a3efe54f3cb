# drumbeat-sim on R ranks writes one complete run file that the analyzer reads, and rank 0
# alone prints the summary (one "particles" line, one "ranks" line).
# cmake -DMPIRUN=... -DR=2 -DSIM=... -DANALYZE=... -DSCENE=... -DOUT=... -P mpi_run_file.cmake
if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()
endif()
file(REMOVE ${OUT})
execute_process(COMMAND ${MPIRUN} --oversubscribe -n ${R} ${SIM} ${SCENE} --duration 0.02
                        --set time.settle_time=0.01 --out ${OUT}
                RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "mpirun -n ${R} drumbeat-sim: exit code ${_rc}; stderr: ${_err}")
endif()
string(REGEX MATCHALL "(^|\n)particles  " _summaries "${_out}")
list(LENGTH _summaries _count)
if(NOT _count EQUAL 1)
  message(FATAL_ERROR "expected one summary (rank 0), got ${_count}: ${_out}")
endif()
if(NOT _out MATCHES "ranks +${R} axial slabs" OR NOT _out MATCHES "closure +[^\n]* % of the (drive work|dissipated energy)")
  message(FATAL_ERROR "summary lacks the ranks or closure line: ${_out}")
endif()
execute_process(COMMAND ${ANALYZE} info ${OUT} RESULT_VARIABLE _rc OUTPUT_VARIABLE _info
                ERROR_VARIABLE _err)
if(NOT _rc EQUAL 0 OR NOT _info MATCHES "\"complete\":true" OR _info MATCHES "\"events\":0,")
  message(FATAL_ERROR "drumbeat-analyze info ${OUT}: exit ${_rc}: ${_info} ${_err}")
endif()
