drumbeat_add_stage(sim)
target_link_libraries(drumbeat_sim
  PUBLIC drumbeat::recorder_interface drumbeat::schema Eigen3::Eigen OpenMP::OpenMP_CXX)
# std::sqrt without the errno branch and its out-of-line call (the engine never reads errno;
# a negative argument still gives NaN, which the stability guard catches).
# -fno-trapping-math: the engine never reads the floating-point exception flags, so GCC may
# evaluate both sides of a select (contact_batch.cpp: without it that loop stays scalar).
target_compile_options(drumbeat_sim PRIVATE -fno-math-errno -fno-trapping-math)

add_executable(drumbeat-sim app/drumbeat_sim.cpp app/check_report.cpp app/run_job.cpp app/run_sinks.cpp app/run_source.cpp app/checkpoint_watch.cpp
    app/phase_rates.cpp)
target_link_libraries(drumbeat-sim PRIVATE drumbeat::sim drumbeat::recorder CLI11::CLI11 fmt::fmt drumbeat_warnings)
