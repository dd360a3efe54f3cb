drumbeat_add_stage(recorder)
target_link_libraries(drumbeat_recorder
  PUBLIC drumbeat::schema
  PRIVATE cppzmq Threads::Threads)

# drumbeat-record --listen ENDPOINT --out RUN.h5 (docs/RECORDER_STREAMS.md "Streams").
add_executable(drumbeat-record app/drumbeat_record.cpp)
target_link_libraries(drumbeat-record PRIVATE drumbeat::recorder CLI11::CLI11 fmt::fmt cppzmq
                                              drumbeat_warnings)
