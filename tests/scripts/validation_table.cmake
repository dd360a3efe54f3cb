# tools/validation-table (the table of docs/VALIDATION.md from the validation tests' log) on a
# hand-written log: what it writes, --check, bad input.
add_test(NAME scripts:unit:validation-table
         COMMAND ${DRUMBEAT_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/validation_table_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts:unit:validation-table PROPERTIES LABELS "unit" TIMEOUT 60)
