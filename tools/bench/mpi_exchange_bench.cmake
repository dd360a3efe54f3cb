# mpi_exchange_bench: the cost of one exchange of the ghosts' messages between two ranks of this
# machine's MPI (posted receives and sends, optionally in pieces, then a 40-byte agreement).
# Not a timed test.   mpirun -n 2 build/bin/mpi_exchange_bench [--bytes B] [--piece P]
if(TARGET drumbeat_sim_mpi)
  add_executable(mpi_exchange_bench ${CMAKE_CURRENT_LIST_DIR}/mpi_exchange_bench.cpp)
  target_link_libraries(mpi_exchange_bench PRIVATE drumbeat::sim_mpi fmt::fmt drumbeat_warnings)
endif()
