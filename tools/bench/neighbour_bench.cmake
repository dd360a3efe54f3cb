# neighbour_bench: neighbour-list build, spatial sort and drum fill timings (not a timed test).
#   build/bin/neighbour_bench [repeats]
add_executable(neighbour_bench ${CMAKE_CURRENT_LIST_DIR}/neighbour_bench.cpp)
target_link_libraries(neighbour_bench PRIVATE drumbeat::sim fmt::fmt drumbeat_warnings)
