drumbeat_add_stage(recorder)
# drumbeat::recorder_interface: the headers alone (event_sink.hpp), for a producer of events that
# hands them to whatever sink its caller chooses (the sim library) without linking the sinks.
add_library(drumbeat_recorder_interface INTERFACE)
add_library(drumbeat::recorder_interface ALIAS drumbeat_recorder_interface)
target_include_directories(drumbeat_recorder_interface INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(drumbeat_recorder_interface INTERFACE drumbeat::schema)
target_link_libraries(drumbeat_recorder
  PUBLIC drumbeat::schema
  PRIVATE cppzmq Threads::Threads)

# drumbeat-record --listen ENDPOINT --out RUN.h5 (docs/RECORDER_STREAMS.md "Streams").
add_executable(drumbeat-record app/drumbeat_record.cpp)
target_link_libraries(drumbeat-record PRIVATE drumbeat::recorder CLI11::CLI11 fmt::fmt cppzmq
                                              drumbeat_warnings)
