# cached_replay_bench: the query service's cached replay, without the service (not a timed test).
#   build/bin/cached_replay_bench FILE [REPEATS] [THREADS] [BLOCK_ROWS] [SORT_ROWS]
add_executable(cached_replay_bench ${CMAKE_CURRENT_LIST_DIR}/cached_replay_bench.cpp)
target_link_libraries(cached_replay_bench PRIVATE drumbeat::analyzer fmt::fmt drumbeat_warnings)
