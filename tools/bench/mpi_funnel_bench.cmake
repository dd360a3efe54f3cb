# mpi_funnel_bench: events/s of an MPI run's one run file written through the event funnel
# (every rank's events gathered to rank 0 and written there); its parallel-HDF5 twin is built by
# tools/bench/mpi_write_bench.sh. Not a timed test.   mpirun -n R build/bin/mpi_funnel_bench
if(TARGET drumbeat_sim_mpi)
  add_executable(mpi_funnel_bench ${CMAKE_CURRENT_LIST_DIR}/mpi_funnel_bench.cpp)
  target_link_libraries(mpi_funnel_bench PRIVATE drumbeat::sim_mpi drumbeat::recorder fmt::fmt
                                                 drumbeat_warnings)
endif()
