# Checkpoints, --resume and --from of drumbeat-sim (checkpoint_resume.sh; docs/HDF5_LAYOUT.md
# "Checkpoints", docs/USER_GUIDE.md "Resume and branch"): a run killed (SIGKILL at three
# simulated times, at a random wall time, inside a checkpoint) or stopped (SIGINT) and resumed,
# and a finished run extended, equal the run that was never interrupted bit for bit on one
# thread and on two (compare_resumed.py); a branch starts from the parent's state at another
# speed and its ledger closes; refused inputs exit 2 with one line and leave the file as it was.
foreach(_part kill1 kill2 in_checkpoint stop branch bad)
  set(_name scripts:integration:checkpoint_resume_${_part})
  add_test(NAME ${_name}
           COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/checkpoint_resume.sh ${_part}
                   $<TARGET_FILE:drumbeat-sim> ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                   ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_resume/${_part} ${DRUMBEAT_PYTHON}
                   ${CMAKE_CURRENT_LIST_DIR}/compare_resumed.py)
  set_tests_properties(${_name} PROPERTIES LABELS "integration;sim" TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "checkpoint_resume [a-z0-9_]+: 0 bad")
  if(_part STREQUAL "kill2") # two threads: two of ctest's slots (cli_sim_run.cmake)
    set_tests_properties(${_name} PROPERTIES PROCESSORS 2)
  endif()
endforeach()

# Checkpoints on MPI ranks (checkpoint_mpi.sh): resumed on other rank counts, 1 → 2 → 1 against
# one process; skipped in a build without MPI.
add_test(NAME scripts:integration:checkpoint_mpi
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/checkpoint_mpi.sh $<TARGET_FILE:drumbeat-sim>
                 ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                 ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_resume/mpi ${DRUMBEAT_PYTHON})
set_tests_properties(scripts:integration:checkpoint_mpi PROPERTIES LABELS "integration;sim"
                     TIMEOUT 300 SKIP_RETURN_CODE 77)
if(DRUMBEAT_WITH_MPI)
  set_property(TEST scripts:integration:checkpoint_mpi APPEND PROPERTY ENVIRONMENT
               "MPIEXEC=${MPIEXEC_EXECUTABLE} --oversubscribe" "OMPI_ALLOW_RUN_AS_ROOT=1"
               "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" "OMP_NUM_THREADS=1")
endif()
