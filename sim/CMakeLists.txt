drumbeat_add_stage(sim)
target_link_libraries(drumbeat_sim
  PUBLIC drumbeat::recorder_interface drumbeat::schema Eigen3::Eigen OpenMP::OpenMP_CXX)
# std::sqrt without the errno branch and its out-of-line call (the engine never reads errno;
# a negative argument still gives NaN, which the stability guard catches).
# -fno-trapping-math: the engine never reads the floating-point exception flags, so GCC may
# evaluate both sides of a select (contact_batch.cpp: without it that loop stays scalar).
target_compile_options(drumbeat_sim PRIVATE -fno-math-errno -fno-trapping-math)

add_executable(drumbeat-sim app/drumbeat_sim.cpp app/check_report.cpp app/run_job.cpp app/run_sinks.cpp app/run_source.cpp app/checkpoint_watch.cpp
    app/phase_rates.cpp app/busy_machine.cpp app/progress_line.cpp)
target_link_libraries(drumbeat-sim PRIVATE drumbeat::sim drumbeat::recorder CLI11::CLI11 fmt::fmt drumbeat_warnings)

# MPI (docs/MPI.md): optional. Without it (or with -DDRUMBEAT_WITH_MPI=OFF) drumbeat-sim is the
# single-process program; with it, drumbeat-sim started by mpirun/srun divides the work among
# the ranks, and started plainly it is still the single-process program.
find_package(MPI COMPONENTS CXX QUIET)
option(DRUMBEAT_WITH_MPI "Build MPI domain decomposition into drumbeat-sim" ${MPI_CXX_FOUND})
if(DRUMBEAT_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "DRUMBEAT_WITH_MPI=ON but no MPI C++ found (Debian: libopenmpi-dev)")
endif()
if(DRUMBEAT_WITH_MPI)
  add_library(drumbeat_sim_mpi STATIC mpi/src/mpi_domain.cpp mpi/src/ghost_exchange.cpp
              mpi/src/mpi_funnel_sink.cpp mpi/src/mpi_records.cpp mpi/src/mpi_restore.cpp
              mpi/src/mpi_work_weights.cpp mpi/src/mpi_migrate.cpp mpi/src/mpi_faces_kept.cpp
              mpi/src/mpi_guard.cpp)
  add_library(drumbeat::sim_mpi ALIAS drumbeat_sim_mpi)
  target_include_directories(drumbeat_sim_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/mpi/include)
  target_link_libraries(drumbeat_sim_mpi PUBLIC drumbeat::sim MPI::MPI_CXX PRIVATE drumbeat_warnings)
  target_sources(drumbeat-sim PRIVATE app/rank_group_mpi.cpp)
  target_link_libraries(drumbeat-sim PRIVATE drumbeat::sim_mpi)
  message(STATUS "drumbeat: MPI support built (MPI ${MPI_CXX_VERSION}: mpirun -n R drumbeat-sim)")
else()
  target_sources(drumbeat-sim PRIVATE app/rank_group_single.cpp)
  message(STATUS "drumbeat: MPI support not built (no MPI C++ found, or DRUMBEAT_WITH_MPI=OFF)")
endif()
