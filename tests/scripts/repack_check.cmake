# cmake -DANALYZE=... -DH5DIFF=... -DIN=RUN.h5 -DWORK=DIR -P repack_check.cmake
# Repacks IN to none, then that to blosc-zstd (lz4 when Blosc is missing) and back to none;
# h5diff compares the decoded datasets of each copy with IN (exit 0: no difference). A repack
# over its own input must exit 2.
if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
function(repack from to compression)
  execute_process(COMMAND ${ANALYZE} repack ${from} ${to} --compression ${compression}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "\"verified\": ?true")
    message(FATAL_ERROR "repack ${from} -> ${to} (${compression}): exit ${rc}: ${out} ${err}")
  endif()
endfunction()
function(same a b)
  foreach(group /events /frames /ledger /particles)
    execute_process(COMMAND ${H5DIFF} ${a} ${b} ${group} ${group}
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "h5diff ${a} ${b} ${group}: exit ${rc}: ${out} ${err}")
    endif()
  endforeach()
endfunction()
repack(${IN} ${WORK}/none.h5 none)
same(${IN} ${WORK}/none.h5)
repack(${WORK}/none.h5 ${WORK}/zstd.h5 blosc-zstd)
same(${IN} ${WORK}/zstd.h5)
repack(${WORK}/zstd.h5 ${WORK}/back.h5 none)
same(${IN} ${WORK}/back.h5)
execute_process(COMMAND ${ANALYZE} repack ${IN} ${IN} --compression lz4 RESULT_VARIABLE rc
                ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "is the input file")
  message(FATAL_ERROR "repack over its input: exit ${rc}: ${err}")
endif()
message(STATUS "repack: none, blosc-zstd and back agree with ${IN}")
