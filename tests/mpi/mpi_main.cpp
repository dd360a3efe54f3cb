// The Catch2 main of the MPI suite: every rank runs every test (each test is collective);
// only rank 0 reports.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <mpi.h>

int main(int argc, char** argv) {
    int provided = MPI_THREAD_SINGLE; // as drumbeat-sim asks (rank_group_mpi.cpp)
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    Catch::Session session;
    int code = session.applyCommandLine(argc, argv);
    if (code == 0) {
        if (rank != 0) {
            session.configData().outputFilename = "%debug"; // quiet: rank 0 speaks
            session.configData().reporterName = "compact";
        }
        code = session.run();
    }
    // A failure on any rank fails the run on every rank.
    int worst = code;
    MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Finalize();
    return worst;
}
