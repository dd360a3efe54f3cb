# tools/run end to end on the tiny drum: the run folder holds run.h5, the analysis JSON (its
# figures checked against the scene and each other), PNG images of a plausible size and a report.md
# that links each of them. And the plot scripts (tools/plots/*.py) refuse a
# missing or wrong input file with exit 2 and one clear stderr line.
#
# Script mode is the checker: cmake -DMODE=run|check|refused|plots -DROOT=... [-DBUILD_DIR=... -DRUNS_DIR=...
# -DSCENE=...] -DPYTHON=... -P tools_run.cmake
if(CMAKE_SCRIPT_MODE_FILE)
  if(MODE STREQUAL "run" OR MODE STREQUAL "check") # check: a run folder already in RUNS_DIR
    if(MODE STREQUAL "run")
      file(REMOVE_RECURSE ${RUNS_DIR})
      execute_process(COMMAND ${CMAKE_COMMAND} -E env SKIP_BUILD=1 BUILD_DIR=${BUILD_DIR}
                              RUNS_DIR=${RUNS_DIR} PYTHON=${PYTHON} ${ROOT}/tools/run ${SCENE}
                      RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
      if(NOT _rc EQUAL 0)
        message(FATAL_ERROR "tools/run exited '${_rc}'\nstdout: ${_out}\nstderr: ${_err}")
      endif()
    endif()
    file(GLOB _dirs LIST_DIRECTORIES true ${RUNS_DIR}/tiny-drum-*)
    list(LENGTH _dirs _n)
    if(NOT _n EQUAL 1)
      message(FATAL_ERROR "expected one run folder ${RUNS_DIR}/tiny-drum-*, found ${_n}: ${_dirs}")
    endif()
    if(MODE STREQUAL "run" AND NOT _err MATCHES "report: ${_dirs}/report.md")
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
    # The figures: PNG images (signature, IHDR) of a plausible size for the plot scripts'
    # figsize at 120 dpi (about 800 x 500 px and more), not empty canvases.
    file(GLOB _pngs RELATIVE ${_dirs} ${_dirs}/plots/*.png)
    foreach(_f ${_pngs})
      file(READ ${_dirs}/${_f} _head LIMIT 24 HEX)
      string(SUBSTRING "${_head}" 0 32 _sig)
      if(NOT _sig STREQUAL "89504e470d0a1a0a0000000d49484452")
        message(FATAL_ERROR "${_dirs}/${_f} is not a PNG image (first bytes ${_sig})")
      endif()
      string(SUBSTRING "${_head}" 32 8 _w)
      string(SUBSTRING "${_head}" 40 8 _h)
      math(EXPR _w "0x${_w}")
      math(EXPR _h "0x${_h}")
      file(SIZE ${_dirs}/${_f} _size)
      if(_w LESS 400 OR _w GREATER 4000 OR _h LESS 250 OR _h GREATER 3000 OR _size LESS 8000)
        message(FATAL_ERROR "${_dirs}/${_f}: ${_w} x ${_h} px, ${_size} bytes; expected 400..4000 "
                            "x 250..3000 px and at least 8000 bytes")
      endif()
    endforeach()
    # The analysis JSON: the figures inside them against the scene and each other.
    file(READ ${_dirs}/info.json _info)
    string(JSON _particles GET "${_info}" particles)
    string(JSON _species_n LENGTH "${_info}" species)
    set(_per_species 0)
    math(EXPR _last "${_species_n} - 1")
    foreach(_k RANGE ${_last})
      string(JSON _c GET "${_info}" species ${_k} particles)
      math(EXPR _per_species "${_per_species} + ${_c}")
    endforeach()
    # tiny-drum.json: "about 200 particles" from its fill and packing fractions.
    if(NOT _per_species EQUAL _particles OR _particles LESS 100 OR _particles GREATER 400)
      message(FATAL_ERROR "info.json: ${_particles} particles (species sum ${_per_species}); "
                          "the tiny drum holds about 200")
    endif()
    string(JSON _events GET "${_info}" events)
    string(JSON _frames GET "${_info}" frames count)
    string(JSON _complete GET "${_info}" complete)
    string(JSON _t1 GET "${_info}" time_span 1)
    if(NOT _complete STREQUAL "ON" OR NOT _events GREATER 0 OR NOT _frames GREATER 1
       OR _t1 LESS 0.19)
      message(FATAL_ERROR "info.json: ${_events} events, ${_frames} frames, complete ${_complete}, "
                          "time span to ${_t1} s")
    endif()
    file(READ ${_dirs}/rrte.json _rrte)
    string(JSON _total GET "${_rrte}" total_rrte)
    string(JSON _rrte_events GET "${_rrte}" events)
    if(NOT _total GREATER 0 OR _rrte_events GREATER _events OR NOT _rrte_events GREATER 0)
      message(FATAL_ERROR "rrte.json: total_rrte ${_total}, ${_rrte_events} events "
                          "(the run has ${_events})")
    endif()
    file(READ ${_dirs}/si.json _si)
    string(JSON _si_n LENGTH "${_si}" frames)
    if(NOT _si_n EQUAL _frames)
      message(FATAL_ERROR "si.json: ${_si_n} frames, the run has ${_frames}")
    endif()
    math(EXPR _last "${_si_n} - 1")
    foreach(_k RANGE ${_last})
      string(JSON _v GET "${_si}" frames ${_k} si)
      string(JSON _type TYPE "${_si}" frames ${_k} si)
      if(NOT _type STREQUAL "NULL" AND (_v LESS 0 OR _v GREATER 1))
        message(FATAL_ERROR "si.json: frame ${_k} si = ${_v}, outside [0, 1]")
      endif()
    endforeach()
    file(READ ${_dirs}/spectrum.json _spectrum)
    string(JSON _counts GET "${_spectrum}" histograms 0 counts)
    string(JSON _bins LENGTH "${_counts}")
    set(_counted 0)
    math(EXPR _last "${_bins} - 1")
    foreach(_k RANGE ${_last})
      string(JSON _c GET "${_counts}" ${_k})
      math(EXPR _counted "${_counted} + ${_c}")
    endforeach()
    if(NOT _counted GREATER 0 OR _counted GREATER _events)
      message(FATAL_ERROR "spectrum.json: ${_counted} events in the histogram (the run has ${_events})")
    endif()
    file(READ ${_dirs}/timeseries.json _ts)
    string(JSON _points LENGTH "${_ts}" points)
    if(NOT _points GREATER 0)
      message(FATAL_ERROR "timeseries.json has no points")
    endif()
    file(READ ${_dirs}/report.md _report)
    string(FIND "${_report}" "${_particles}" _at)
    if(_at EQUAL -1)
      message(FATAL_ERROR "report.md does not give the particle count ${_particles}")
    endif()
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
  elseif(MODE STREQUAL "refused")
    # SIM-ARGS drumbeat-sim refuses (exit 2): tools/run exits 2 too, names the bad argument and
    # leaves no run folder and nothing in its TMPDIR; so does a scene file that does not exist.
    # And a simulation the stability guard stops (below).
    file(REMOVE_RECURSE ${RUNS_DIR} ${RUNS_DIR}-tmp)
    file(MAKE_DIRECTORY ${RUNS_DIR}-tmp)
    foreach(_case "${SCENE};--set;drum.no_such_key=1" "${RUNS_DIR}/no-such-scene.json")
      execute_process(COMMAND ${CMAKE_COMMAND} -E env SKIP_BUILD=1 BUILD_DIR=${BUILD_DIR}
                              RUNS_DIR=${RUNS_DIR} PYTHON=${PYTHON} TMPDIR=${RUNS_DIR}-tmp
                              ${ROOT}/tools/run ${_case}
                      RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
      file(GLOB _left LIST_DIRECTORIES true ${RUNS_DIR}/* ${RUNS_DIR}-tmp/*)
      if(NOT _rc EQUAL 2 OR _left)
        message(FATAL_ERROR "tools/run ${_case}: exit '${_rc}' (expected 2), left behind: "
                            "'${_left}'\nstderr: ${_err}")
      endif()
      if(_case MATCHES "no_such_key" AND NOT _err MATCHES
         "step 'simulate' failed \\(exit 2: bad input\\)\n +drumbeat-sim: error: [^\n]*unknown key \"no_such_key\"")
        message(FATAL_ERROR "tools/run did not pass drumbeat-sim's error line on: ${_err}")
      endif()
      # Only the simulation's error: not the live analyzer's "no hello received" after it.
      if(_err MATCHES "drumbeat-analyze: error|no hello")
        message(FATAL_ERROR "tools/run ${_case} printed the live analyzer's error: ${_err}")
      endif()
    endforeach()
    if(NOT _err MATCHES "tools/run: error: scene file not found: ${RUNS_DIR}/no-such-scene.json")
      message(FATAL_ERROR "tools/run on a missing scene: stderr ${_err}")
    endif()
    # drumbeat-sim stopped by its stability guard (exit 3; a time step of 2 T_R overshoots while
    # settling, tests/scripts/cli_sim_run.cmake): tools/run exits 1, says so and prints the
    # guard's line, not the live analyzer's; the run folder stays, without the live socket file.
    execute_process(COMMAND ${CMAKE_COMMAND} -E env SKIP_BUILD=1 BUILD_DIR=${BUILD_DIR}
                            RUNS_DIR=${RUNS_DIR} PYTHON=${PYTHON} TMPDIR=${RUNS_DIR}-tmp
                            ${ROOT}/tools/run ${SCENE} --set time.step=1.03e-4
                    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
    file(GLOB _dirs LIST_DIRECTORIES true ${RUNS_DIR}/tiny-drum-*)
    list(LENGTH _dirs _n)
    file(GLOB _left ${RUNS_DIR}-tmp/* ${_dirs}/live.ipc)
    if(NOT _n EQUAL 1 OR NOT _rc EQUAL 1 OR NOT _err MATCHES
       "step 'simulate' failed \\(exit 3: stopped by the stability guard\\); log: .* +drumbeat-sim: error: stopped by the stability guard"
       OR _err MATCHES "drumbeat-analyze: error|no hello" OR _left)
      message(FATAL_ERROR "tools/run on an unstable time step: exit '${_rc}' (expected 1), left "
                          "behind '${_left}'\nstderr: ${_err}")
    endif()
    file(REMOVE_RECURSE ${RUNS_DIR} ${RUNS_DIR}-tmp)
    message(STATUS "tools/run refused: ok")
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

add_test(NAME tools:integration:run-refused-sim-args
         COMMAND ${CMAKE_COMMAND} -DMODE=refused -DROOT=${PROJECT_SOURCE_DIR}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR} -DRUNS_DIR=${CMAKE_CURRENT_BINARY_DIR}/tools_run_refused
                 -DSCENE=${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json -DPYTHON=${DRUMBEAT_PYTHON}
                 -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(tools:integration:run-refused-sim-args PROPERTIES
  LABELS "integration;tools" TIMEOUT 120)

add_test(NAME tools:integration:plot-scripts-bad-input
         COMMAND ${CMAKE_COMMAND} -DMODE=plots -DROOT=${PROJECT_SOURCE_DIR}
                 -DSCENE=${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json -DPYTHON=${DRUMBEAT_PYTHON}
                 -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(tools:integration:plot-scripts-bad-input PROPERTIES
  LABELS "integration;tools" TIMEOUT 120)

# tools/run --resume: a folder's run carried on equals a straight run; analyses redone.
add_test(NAME tools:integration:run-resume
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/tools_run_resume.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tools_run_resume ${DRUMBEAT_PYTHON})
set_tests_properties(tools:integration:run-resume PROPERTIES
  LABELS "integration;tools" TIMEOUT 600 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "tools_run_resume: ok")
