# Every document the repository cites is in the repository, and every cited section exists
# (docs/DESIGN.md §N, docs/PHYSICS.md §N.M, ...): tests/scripts/check_citations.py prints
# FILE:LINE of each citation of an outside note, absolute path, missing doc, missing section or
# broken link. The self-test plants one of each in a scratch tree and requires it to be found.
add_test(NAME scripts:unit:citations
         COMMAND ${DRUMBEAT_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/check_citations.py ${PROJECT_SOURCE_DIR})
add_test(NAME scripts:unit:citations_self_test
         COMMAND ${DRUMBEAT_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/check_citations.py --self-test)
set_tests_properties(scripts:unit:citations scripts:unit:citations_self_test
                     PROPERTIES LABELS "unit" TIMEOUT 60)
