# file_sink_bench: sustained events/s through recorder::FileSink into a file, bytes per event on
# disk, and the producer-side cost per event (time inside write_events). Not a timed test.
#   build/bin/file_sink_bench [--events N] [--batch B] [--ids] [--dir DIR] [--queue-mib M] [--rate R]
add_executable(file_sink_bench ${CMAKE_CURRENT_LIST_DIR}/file_sink_bench.cpp)
target_link_libraries(file_sink_bench PRIVATE drumbeat::recorder fmt::fmt drumbeat_warnings)
