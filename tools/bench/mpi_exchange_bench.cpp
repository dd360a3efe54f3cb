// mpi_exchange_bench: what one exchange of the ghosts' messages costs between two ranks of this
// machine's MPI, apart from the work around it (sim::GhostExchange's pattern: each rank posts
// its receives and sends of B bytes to the other, optionally in pieces of at most P bytes, and
// waits for all of them; then a 40-byte MPI_Allgather, as the step's agreement). It tells the
// transport's cost for a message size (eager copy or a rendezvous with a single-copy get) from
// the run's waiting for the other rank. Not a timed test: docs/PERFORMANCE.md puts its figures
// beside the run's (`DRUMBEAT_MPI_TIMES=1 mpirun -n 2 drumbeat-sim … --out`).
//
//   mpirun -n 2 build/bin/mpi_exchange_bench [--bytes B (16000)] [--piece P (0: one message)]
//          [--iterations K (20000)]
//
// Rank 0 prints the mean µs per exchange (posting to the end of the wait) and per iteration
// (with the agreement).
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <mpi.h>
#include <string>
#include <vector>

namespace {

int g_rank = 0; ///< only rank 0 speaks

struct Options {
    long bytes = 16000;
    long piece = 0;
    long iterations = 20000;
};

long value_of(int argc, char** argv, int& k) {
    if (k + 1 >= argc) {
        if (g_rank == 0) {
            fmt::print(stderr, "mpi_exchange_bench: {} needs a value\n", argv[k]);
        }
        std::exit(2);
    }
    char* end = nullptr;
    const long v = std::strtol(argv[++k], &end, 10);
    if (end == argv[k] || *end != '\0' || v < 0) {
        if (g_rank == 0) {
            fmt::print(stderr, "mpi_exchange_bench: {} {}: give a whole number >= 0\n", argv[k - 1],
                       argv[k]);
        }
        std::exit(2);
    }
    return v;
}

Options parse(int argc, char** argv) {
    Options o;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--bytes") {
            o.bytes = value_of(argc, argv, k);
        } else if (a == "--piece") {
            o.piece = value_of(argc, argv, k);
        } else if (a == "--iterations") {
            o.iterations = std::max(1L, value_of(argc, argv, k));
        } else {
            fmt::print(stderr,
                       "mpi_exchange_bench: unknown option {} (--bytes, --piece, "
                       "--iterations)\n",
                       a);
            std::exit(2);
        }
    }
    return o;
}

} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0;
    int size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    g_rank = rank;
    const Options o = parse(argc, argv);
    if (size != 2) {
        if (rank == 0) {
            fmt::print(stderr, "mpi_exchange_bench: run it on 2 ranks (mpirun -n 2)\n");
        }
        MPI_Finalize();
        return 2;
    }
    const int other = 1 - rank;
    const auto n = static_cast<std::size_t>(o.bytes / 8);
    const std::size_t piece =
        o.piece == 0 ? std::max<std::size_t>(n, 1) : std::max<std::size_t>(1, o.piece / 8);
    std::vector<double> out(n, 1.0);
    std::vector<double> in(n, 0.0);
    std::vector<MPI_Request> requests;
    double mine[5] = {1, 0, 0, 0, 0};
    double all[10];
    MPI_Barrier(MPI_COMM_WORLD);
    double exchange = 0;
    const double start = MPI_Wtime();
    for (long it = 0; it < o.iterations; ++it) {
        const double t0 = MPI_Wtime();
        requests.clear();
        for (std::size_t at = 0; at < n; at += piece) {
            requests.emplace_back();
            MPI_Irecv(in.data() + at, static_cast<int>(std::min(piece, n - at)), MPI_DOUBLE, other,
                      7, MPI_COMM_WORLD, &requests.back());
        }
        for (std::size_t at = 0; at < n; at += piece) {
            requests.emplace_back();
            MPI_Isend(out.data() + at, static_cast<int>(std::min(piece, n - at)), MPI_DOUBLE, other,
                      7, MPI_COMM_WORLD, &requests.back());
        }
        MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
        exchange += MPI_Wtime() - t0;
        MPI_Allgather(mine, 5, MPI_DOUBLE, all, 5, MPI_DOUBLE, MPI_COMM_WORLD);
    }
    const double total = MPI_Wtime() - start;
    if (rank == 0) {
        const auto k = static_cast<double>(o.iterations);
        fmt::print("bytes {} piece {} ({} messages each way): {:.2f} us per exchange, {:.2f} us "
                   "per iteration with the agreement\n",
                   8 * n, o.piece, (n + piece - 1) / piece, 1e6 * exchange / k, 1e6 * total / k);
    }
    MPI_Finalize();
    return 0;
}
