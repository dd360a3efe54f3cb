# The stage boundaries of docs/ARCHITECTURE.md (who may include and link what), checked on the
# sources: tests/scripts/check_boundaries.py prints FILE:LINE of each forbidden include or link.
add_test(NAME scripts:unit:boundaries
         COMMAND ${DRUMBEAT_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/check_boundaries.py ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts:unit:boundaries PROPERTIES LABELS "unit" TIMEOUT 60)
