# drumbeat-analyze: the Catch2 CLI tests (tests/analyzer/cli_analyze_test.cpp) exec the binary,
# so it is built with the analyzer suite; they also open HDF5 outputs with the C API.
if(TARGET drumbeat_analyzer_tests AND TARGET drumbeat-analyze)
  add_dependencies(drumbeat_analyzer_tests drumbeat-analyze)
  target_link_libraries(drumbeat_analyzer_tests PRIVATE HDF5::HDF5)
endif()
# --help on every subcommand exits 0 and shows its usage.
foreach(_sub info rrte si lacey spectrum timeseries compare)
  add_test(NAME cli:analyze-help:${_sub} COMMAND $<TARGET_FILE:drumbeat-analyze> ${_sub} --help)
  set_tests_properties(cli:analyze-help:${_sub} PROPERTIES LABELS "unit;cli" TIMEOUT 30
                       PASS_REGULAR_EXPRESSION "Usage: .*${_sub}")
endforeach()
