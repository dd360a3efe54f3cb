# End to end: drumbeat-sim --out and --stream into drumbeat-record give identical files.
add_test(NAME scripts:integration:sim_out_equals_stream_record
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/sim_record_identical.sh
                 $<TARGET_FILE:drumbeat-sim> $<TARGET_FILE:drumbeat-record>
                 ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                 ${CMAKE_CURRENT_BINARY_DIR}/sim_record ${DRUMBEAT_PYTHON}
                 ${CMAKE_CURRENT_LIST_DIR}/compare_runs.py)
set_tests_properties(scripts:integration:sim_out_equals_stream_record PROPERTIES
  LABELS "integration;recorder" TIMEOUT 300 PASS_REGULAR_EXPRESSION "identical: [1-9]")

# The same from 2 MPI ranks (docs/MPI.md): rank 0 streams what the funnel gathers.
if(DRUMBEAT_WITH_MPI)
  add_test(NAME "mpi: drumbeat-sim on 2 ranks streams the file it writes"
           COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/sim_record_identical.sh
                   $<TARGET_FILE:drumbeat-sim> $<TARGET_FILE:drumbeat-record>
                   ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                   ${CMAKE_CURRENT_BINARY_DIR}/sim_record_mpi ${DRUMBEAT_PYTHON}
                   ${CMAKE_CURRENT_LIST_DIR}/compare_runs.py)
  set_tests_properties("mpi: drumbeat-sim on 2 ranks streams the file it writes" PROPERTIES
    LABELS "mpi;integration;recorder" TIMEOUT 300 PROCESSORS 2
    PASS_REGULAR_EXPRESSION "identical: [1-9]"
    ENVIRONMENT "LAUNCH=${MPIEXEC_EXECUTABLE} --oversubscribe -n 2;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
endif()
