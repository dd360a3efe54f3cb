# tools/run end to end on the tiny drum: the run folder holds run.h5, the analysis JSON, non-empty
# PNGs and a report.md that links each of them. And the plot scripts (tools/plots/*.py) refuse a
# missing or wrong input file with exit 2 and one clear stderr line.
#
# Script mode is the checker: cmake -DMODE=run|plots -DROOT=... [-DBUILD_DIR=... -DRUNS_DIR=...
# -DSCENE=...] -DPYTHON=... -P tools_run.cmake
if(CMAKE_SCRIPT_MODE_FILE)
  if(MODE STREQUAL "run")
    file(REMOVE_RECURSE ${RUNS_DIR})
    execute_process(COMMAND ${CMAKE_COMMAND} -E env SKIP_BUILD=1 BUILD_DIR=${BUILD_DIR}
                            RUNS_DIR=${RUNS_DIR} PYTHON=${PYTHON} ${ROOT}/tools/run ${SCENE}
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
    if(NOT _rc EQUAL 0)
      message(FATAL_ERROR "tools/run exited '${_rc}'\nstdout: ${_out}\nstderr: ${_err}")
    endif()
    file(GLOB _dirs LIST_DIRECTORIES true ${RUNS_DIR}/tiny-drum-*)
    list(LENGTH _dirs _n)
    if(NOT _n EQUAL 1)
      message(FATAL_ERROR "expected one run folder ${RUNS_DIR}/tiny-drum-*, found ${_n}: ${_dirs}")
    endif()
    if(NOT _err MATCHES "report: ${_dirs}/report.md")
      message(FATAL_ERROR "tools/run did not print where the report is; stderr: ${_err}")
    endif()
    set(_need run.h5 run.xmf info.json rrte.json rrte.h5 rrte.xmf live-rrte.json si.json spectrum.json timeseries.json
              report.md plots/rrte-map.png plots/si.png plots/profile.png plots/spectrum.png
              plots/ledger.png plots/rrte-vs-si.png)
    foreach(_f ${_need})
      if(NOT EXISTS ${_dirs}/${_f})
        message(FATAL_ERROR "run folder ${_dirs} lacks ${_f}")
      endif()
      file(SIZE ${_dirs}/${_f} _size)
      if(_size LESS 100)
        message(FATAL_ERROR "${_dirs}/${_f} has only ${_size} bytes")
      endif()
    endforeach()
    file(READ ${_dirs}/report.md _report)
    file(GLOB _pngs RELATIVE ${_dirs} ${_dirs}/plots/*.png)
    foreach(_f ${_pngs} info.json rrte.json rrte.h5 rrte.xmf si.json spectrum.json timeseries.json run.h5)
      string(FIND "${_report}" "](${_f})" _at)
      if(_at EQUAL -1)
        message(FATAL_ERROR "report.md does not link ${_f}")
      endif()
    endforeach()
    foreach(_key "particles" "simulated time" "particle-steps/s" "ledger closure" "total RRTE" "final SI")
      string(FIND "${_report}" "${_key}" _at)
      if(_at EQUAL -1)
        message(FATAL_ERROR "report.md lacks '${_key}'")
      endif()
    endforeach()
    # The live total RRTE must equal the file replay's: same events, same accumulation code, same
    # serialiser (live_source_test checks the maps cell by cell).
    file(READ ${_dirs}/live-rrte.json _live)
    file(READ ${_dirs}/rrte.json _file)
    string(JSON _a GET "${_live}" total_rrte)
    string(JSON _b GET "${_file}" total_rrte)
    if(NOT _a STREQUAL _b)
      message(FATAL_ERROR "live total RRTE ${_a} differs from the file's ${_b}")
    endif()
    message(STATUS "tools/run ok: ${_dirs}")
  elseif(MODE STREQUAL "plots")
    set(_missing /nonexistent-dir/none.json)
    foreach(_s rrte_maps si spectrum ledger profile rrte_vs_si radial_axial cross_section)
      execute_process(COMMAND ${PYTHON} ${ROOT}/tools/plots/${_s}.py ${_missing} --out /nonexistent-dir/x.png
                      RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
      string(STRIP "${_err}" _err)
      if(NOT _rc EQUAL 2 OR NOT _err MATCHES "^${_s}.py: error: ${_missing}: no such file; expected [^\n]+$")
        message(FATAL_ERROR "${_s}.py on a missing file: exit '${_rc}', stderr '${_err}'")
      endif()
    endforeach()
    # Wrong files: a scene JSON is no analysis JSON, and no run file.
    foreach(_s rrte_maps si spectrum profile rrte_vs_si ledger radial_axial cross_section)
      execute_process(COMMAND ${PYTHON} ${ROOT}/tools/plots/${_s}.py ${SCENE} --out /nonexistent-dir/x.png
                      RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
      string(STRIP "${_err}" _err)
      if(NOT _rc EQUAL 2 OR NOT _err MATCHES "^${_s}.py: error: ${SCENE}: [^\n]+; expected [^\n]+$")
        message(FATAL_ERROR "${_s}.py on a wrong file: exit '${_rc}', stderr '${_err}'")
      endif()
    endforeach()
    execute_process(COMMAND ${PYTHON} ${ROOT}/tools/report.py /nonexistent-dir
                    RESULT_VARIABLE _rc ERROR_VARIABLE _err)
    if(NOT _rc EQUAL 2 OR NOT _err MATCHES "report.py: error: /nonexistent-dir: no such folder")
      message(FATAL_ERROR "report.py on a missing folder: exit '${_rc}', stderr '${_err}'")
    endif()
  endif()
  return()
endif()

add_test(NAME tools:integration:run-tiny-drum
         COMMAND ${CMAKE_COMMAND} -DMODE=run -DROOT=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DRUNS_DIR=${CMAKE_CURRENT_BINARY_DIR}/tools_run_runs
                 -DSCENE=${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json -DPYTHON=${DRUMBEAT_PYTHON}
                 -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(tools:integration:run-tiny-drum PROPERTIES
  LABELS "integration;tools" TIMEOUT 900 RUN_SERIAL TRUE)

add_test(NAME tools:integration:plot-scripts-bad-input
         COMMAND ${CMAKE_COMMAND} -DMODE=plots -DROOT=${PROJECT_SOURCE_DIR}
                 -DSCENE=${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json -DPYTHON=${DRUMBEAT_PYTHON}
                 -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(tools:integration:plot-scripts-bad-input PROPERTIES
  LABELS "integration;tools" TIMEOUT 120)
