# drumbeat-record is run as a process by tests/recorder/record_process_test.cpp (posix_spawn of
# ${CMAKE_BINARY_DIR}/bin/drumbeat-record): build it whenever the recorder suite is built.
if(TARGET drumbeat_recorder_tests AND TARGET drumbeat-record)
  add_dependencies(drumbeat_recorder_tests drumbeat-record)
endif()
