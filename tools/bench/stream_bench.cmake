# stream_bench: events/s through StreamSink (PUSH) -> StreamReceiver (PULL) over ipc and tcp
# loopback (not a timed test).   build/bin/stream_bench [events] [batch]
add_executable(stream_bench ${CMAKE_CURRENT_LIST_DIR}/stream_bench.cpp)
target_link_libraries(stream_bench PRIVATE drumbeat::recorder fmt::fmt drumbeat_warnings)
