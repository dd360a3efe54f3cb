# Benchmarks (not timed tests): see docs/PERFORMANCE.md for how to run them and the figures.
include(${CMAKE_CURRENT_LIST_DIR}/neighbour_bench.cmake)
