# Benchmarks (not timed tests): see docs/PERFORMANCE.md for how to run them and the figures.
include(${CMAKE_CURRENT_LIST_DIR}/neighbour_bench.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/sim_bench.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/analyze_bench.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/file_sink_bench.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/stream_bench.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/cached_replay_bench.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/mpi_funnel_bench.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/mpi_exchange_bench.cmake)
