# sim_bench: whole-step DEM throughput on a scene (default scenes/paper-F10-n40.json), events off
# (no sink), null sink and memory sink; not a timed test. See docs/PERFORMANCE.md.
#   build/bin/sim_bench [scene.json] [--steps N] [--repeats R] [--settle S] [--sink none,null,memory]
#   tools/bench/run_sim_bench.sh runs it as documented.
add_executable(sim_bench ${CMAKE_CURRENT_LIST_DIR}/sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE drumbeat::sim drumbeat::recorder CLI11::CLI11 fmt::fmt drumbeat_warnings)
target_compile_definitions(sim_bench PRIVATE DRUMBEAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
