# Test suites: one Catch2 executable per stage, tests/<stage>/*.cpp.
# Tiers (docs/ARCHITECTURE.md "Tests"), selected by Catch2 tag and registered as CTest labels:
#   [unit]        under a second each          ctest -L unit
#   [integration] seconds                      ctest -L integration
#   [validation]  physics against analytic results, cheap enough for CI   ctest -L validation
#   [.slow]       hidden: long validation runs, run by hand: drumbeat_sim_tests "[.slow]"
include(Catch)

add_library(drumbeat_catch_main OBJECT support/catch_main.cpp support/scratch_dirs.cpp)
target_link_libraries(drumbeat_catch_main PUBLIC Catch2::Catch2)
target_compile_definitions(drumbeat_catch_main PUBLIC
  DRUMBEAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DRUMBEAT_BINARY_DIR="${PROJECT_BINARY_DIR}")

function(drumbeat_add_test_suite stage)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(NOT _src)
    return()
  endif()
  set(target drumbeat_${stage}_tests)
  add_executable(${target} ${_src} $<TARGET_OBJECTS:drumbeat_catch_main>)
  target_link_libraries(${target} PRIVATE Catch2::Catch2 drumbeat_warnings ${ARGN})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${target} PRIVATE
    DRUMBEAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DRUMBEAT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  foreach(tier unit integration validation)
    # -w NoTests: a ctest entry whose name no longer matches its Catch2 test (a ';' in a test
    # name splits the CMake list) fails instead of passing with "No tests ran".
    catch_discover_tests(${target} TEST_SPEC "[${tier}]" TEST_PREFIX "${stage}:${tier}: "
                         EXTRA_ARGS -w NoTests
                         PROPERTIES LABELS "${tier};${stage}" TIMEOUT 600)
  endforeach()
endfunction()

drumbeat_add_test_suite(schema drumbeat::schema HDF5::HDF5)
drumbeat_add_test_suite(recorder drumbeat::recorder)
drumbeat_add_test_suite(sim drumbeat::sim drumbeat::recorder)
# drumbeat-sim's own logic that has a unit test (the rest of sim/app is exercised end to end).
target_sources(drumbeat_sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/app/phase_rates.cpp
                                          ${PROJECT_SOURCE_DIR}/sim/app/busy_machine.cpp
                                          ${PROJECT_SOURCE_DIR}/sim/app/progress_line.cpp)
target_include_directories(drumbeat_sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/app)
drumbeat_add_test_suite(analyzer drumbeat::analyzer cppzmq)

# Scripted tests (h5py, command-line behaviour) live in tests/scripts/CMakeLists.txt.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/CMakeLists.txt)
  add_subdirectory(scripts)
endif()

# The MPI suite (docs/MPI.md), with a build that has MPI: each test runs the one executable on
# R ranks under mpirun (ranks × threads ≤ 2). OpenMPI refuses to run as root unless told (CI).
if(DRUMBEAT_WITH_MPI)
  # The properties of every test of the label: both of ctest's slots (ranks × threads = 2), run
  # as root allowed, one thread a rank; PASS: a regular expression the output must match.
  function(drumbeat_mpi_test_properties name timeout)
    set_tests_properties(${name} PROPERTIES LABELS "mpi" TIMEOUT ${timeout} PROCESSORS 2
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
    if(ARGC GREATER 2)
      set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${ARGV2}")
    endif()
  endfunction()
  add_executable(drumbeat_mpi_tests mpi/mpi_main.cpp mpi/mpi_equality_test.cpp mpi/mpi_balance_test.cpp
                 mpi/mpi_guard_test.cpp mpi/mpi_funnel_test.cpp mpi/mpi_output_test.cpp
                 mpi/mpi_restore_test.cpp)
  target_link_libraries(drumbeat_mpi_tests PRIVATE Catch2::Catch2 drumbeat::sim_mpi
                        drumbeat::recorder drumbeat_warnings)
  target_compile_definitions(drumbeat_mpi_tests PRIVATE DRUMBEAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  foreach(ranks 2 3)
    set(_name "mpi: equal to one process on ${ranks} ranks")
    add_test(NAME ${_name}
             COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks}
                     $<TARGET_FILE:drumbeat_mpi_tests> "[mpi]")
    drumbeat_mpi_test_properties(${_name} 120)
    # drumbeat-sim on R ranks: one run file the analyzer reads, the summary from rank 0 only
    set(_name "mpi: drumbeat-sim on ${ranks} ranks writes one run file")
    add_test(NAME ${_name}
             COMMAND ${CMAKE_COMMAND} -DMPIRUN=${MPIEXEC_EXECUTABLE} -DR=${ranks}
                     -DSIM=$<TARGET_FILE:drumbeat-sim> -DANALYZE=$<TARGET_FILE:drumbeat-analyze>
                     -DSCENE=${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/mpi-run-${ranks}.h5
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_run_file.cmake)
    drumbeat_mpi_test_properties(${_name} 120)
  endforeach()
  # SIGTERM to mpirun stops every rank cleanly; the run file is marked incomplete.
  set(_name "mpi: SIGTERM stops every rank and marks the run file incomplete")
  add_test(NAME ${_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_signal.sh ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:drumbeat-sim> $<TARGET_FILE:drumbeat-analyze>
                   ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi-signal.h5 mpirun)
  drumbeat_mpi_test_properties(${_name} 120 "mpi_signal \\(mpirun\\): ok")
  # SIGTERM to one rank alone: every rank stops, rank 0 names the signal that rank got.
  set(_name "mpi: SIGTERM to one rank stops every rank and names the signal")
  add_test(NAME ${_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_signal.sh ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:drumbeat-sim> $<TARGET_FILE:drumbeat-analyze>
                   ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi-signal-rank.h5 rank1)
  drumbeat_mpi_test_properties(${_name} 120 "mpi_signal \\(rank1\\): ok")
  # Bad input: exit code 2 on every rank, the error line from rank 0 only.
  set(_name "mpi: bad input is refused with one error line and exit code 2")
  add_test(NAME ${_name}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_bad_input.sh ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:drumbeat-sim> ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json)
  drumbeat_mpi_test_properties(${_name} 120 "mpi_bad_input: ok")
  # The progress line counts every rank's events; --progress-every 0 writes one per frame.
  set(_name "mpi: the progress line counts the events of every rank")
  add_test(NAME ${_name}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_progress.sh ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:drumbeat-sim> ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi-progress)
  drumbeat_mpi_test_properties(${_name} 120 "mpi_progress: ok")
  # A sparse run: no pair in the first list, a rank that owns none; ends and equals one process.
  set(_name "mpi: a sparse run with a rank that owns no particle equals one process")
  add_test(NAME ${_name}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_sparse.sh ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:drumbeat-sim> ${PROJECT_SOURCE_DIR}/tests/scenes/two-sphere-axial.json
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi-sparse /usr/bin/python3)
  drumbeat_mpi_test_properties(${_name} 200 "mpi_sparse: ok")
  # Work-balanced slabs on the banded drum (uneven axial load) equal one process.
  set(_name "mpi: work-balanced slabs of a banded drum equal one process")
  add_test(NAME ${_name}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_banded.sh ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:drumbeat-sim> ${PROJECT_SOURCE_DIR}/tests/scenes/banded-drum.json
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi-banded /usr/bin/python3)
  drumbeat_mpi_test_properties(${_name} 300 "mpi_banded: ok")
  # The stability guard on one rank (a wall overlap of a particle another rank does not own)
  # stops every rank with the one message and exit code 3.
  set(_name "mpi: the stability guard stops every rank with exit code 3")
  add_test(NAME ${_name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${MPIEXEC_EXECUTABLE};--oversubscribe;-n;2;$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json;--set;time.step=4e-4;--set;time.settle_time=0"
                   -DRC=3 "-DMATCH=drumbeat-sim: error: stopped by the stability guard: simulation unstable at t = [^\n]*overlap of particle [0-9]+ with the drum wall"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/expect_exit.cmake)
  drumbeat_mpi_test_properties(${_name} 120)
endif()
