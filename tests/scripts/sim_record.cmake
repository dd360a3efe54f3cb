# End to end: drumbeat-sim --out and --stream into drumbeat-record give identical files.
add_test(NAME scripts:integration:sim_out_equals_stream_record
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/sim_record_identical.sh
                 $<TARGET_FILE:drumbeat-sim> $<TARGET_FILE:drumbeat-record>
                 ${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json
                 ${CMAKE_CURRENT_BINARY_DIR}/sim_record ${DRUMBEAT_PYTHON}
                 ${CMAKE_CURRENT_LIST_DIR}/compare_runs.py)
set_tests_properties(scripts:integration:sim_out_equals_stream_record PROPERTIES
  LABELS "integration;recorder" TIMEOUT 300 PASS_REGULAR_EXPRESSION "identical: [1-9]")
