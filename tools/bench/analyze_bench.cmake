# analyze_bench: end-to-end events/s of the rrte file replay (not a timed test).
#   build/bin/analyze_bench [EVENTS] [FILE]
add_executable(analyze_bench ${CMAKE_CURRENT_LIST_DIR}/analyze_bench.cpp)
target_link_libraries(analyze_bench PRIVATE drumbeat::analyzer fmt::fmt drumbeat_warnings)
