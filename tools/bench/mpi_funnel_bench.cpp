// mpi_funnel_bench: the cost of writing the one run file of an MPI run through the event funnel
// (sim::MpiFunnelSink: every rank's events gathered to rank 0 at each frame and flush, merged by
// time, written there through recorder::FileSink). Its twin, mpi_phdf5_bench.cpp, writes the same
// events with parallel HDF5 (every rank its own slice, collectively);
// tools/bench/mpi_write_bench.sh runs both in interleaved rounds. Not a timed test.
//
//   mpirun -n R build/bin/mpi_funnel_bench [--events N (per rank, 4,000,000)]
//          [--batch B (events per rank per step, 512)] [--gather G (steps per gather, 128)]
//          [--dir DIR (system temp dir)] [--keep]
//
// Each rank makes B events per step with times t = (s·B + k)·Δt + r·Δt/R (so the merge at rank 0
// interleaves every rank's events), hands them to its funnel, and every G steps the funnel
// gathers (MpiFunnelSink::write_frame, as at a frame of a run; the file sink flushes on its own
// interval, as in a run). Rank 0 prints the wall time
// from begin_run to the closed file, events/s over all ranks, and bytes/event on disk.
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/sim/mpi_funnel_sink.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <mpi.h>
#include <random>
#include <string>
#include <unistd.h>

using namespace drumbeat;

namespace {

schema::RunMeta bench_meta() {
    schema::RunMeta meta;
    meta.run_id = "mpi-funnel-bench";
    meta.scene_json = "{}";
    meta.species = {{"media", "media", "steel", 0.012, 7800.0},
                    {"abrasive", "abrasive", "glass", 0.006, 2500.0}};
    meta.pairs = schema::PairTable({"media", "abrasive"});
    meta.particles.species = {0, 1};
    meta.particles.radius = {0.006f, 0.003f};
    return meta;
}

/// One step's events of `rank` of `ranks` (random values in the paper scene's ranges).
void fill_step(schema::EventBatch& b, std::uint64_t step, int rank, int ranks, std::mt19937& rng) {
    constexpr double kDt = 1e-8;
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const std::size_t n = b.events.size();
    for (std::size_t k = 0; k < n; ++k) {
        schema::CollisionEvent& e = b.events[k];
        e.time = (static_cast<double>(step * n + k) + static_cast<double>(rank) / ranks) * kDt;
        e.position[0] = 0.4f * u(rng) - 0.2f;
        e.position[1] = 0.4f * u(rng) - 0.2f;
        e.position[2] = 0.4f * u(rng);
        e.energy_normal = 1e-5f * u(rng);
        e.energy_tangential = 1e-6f * u(rng);
        e.energy_rolling = 1e-7f * u(rng);
        e.impact_speed = u(rng);
        e.pair = static_cast<std::uint8_t>(u(rng) * 2.99f);
        e.kind = u(rng) < 0.2f ? schema::EventKind::segment : schema::EventKind::closed;
    }
}

} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0;
    int ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    std::uint64_t events = 4'000'000;
    std::size_t batch = 512;
    std::uint64_t gather = 128;
    std::filesystem::path dir = std::filesystem::temp_directory_path();
    bool keep = false;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--keep") {
            keep = true;
        } else if (k + 1 < argc && a == "--events") {
            events = std::strtoull(argv[++k], nullptr, 10);
        } else if (k + 1 < argc && a == "--batch") {
            batch = std::strtoull(argv[++k], nullptr, 10);
        } else if (k + 1 < argc && a == "--gather") {
            gather = std::strtoull(argv[++k], nullptr, 10);
        } else if (k + 1 < argc && a == "--dir") {
            dir = argv[++k];
        } else {
            if (rank == 0) {
                fmt::print(stderr, "usage: mpirun -n R mpi_funnel_bench [--events N] [--batch B] "
                                   "[--gather G] [--dir DIR] [--keep]\n");
            }
            MPI_Finalize();
            return 2;
        }
    }
    batch = std::max<std::size_t>(batch, 1);
    gather = std::max<std::uint64_t>(gather, 1);
    // Every rank agrees on the file name (rank 0's pid).
    long pid = static_cast<long>(::getpid());
    MPI_Bcast(&pid, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    const auto path = dir / fmt::format("mpi_funnel_bench_{}.h5", pid);

    std::mt19937 rng(1234u + static_cast<unsigned>(rank));
    schema::EventBatch b;
    b.events.resize(batch);
    const std::uint64_t steps = (events + batch - 1) / batch;
    MPI_Barrier(MPI_COMM_WORLD);
    const double t0 = MPI_Wtime();
    double generate = 0;
    {
        recorder::FileSinkOptions options;
        options.write_xdmf = false;
        std::unique_ptr<recorder::FileSink> file;
        if (rank == 0) {
            file = std::make_unique<recorder::FileSink>(path, options);
        }
        sim::MpiFunnelSink funnel(MPI_COMM_WORLD, file.get());
        schema::Frame frame;
        frame.position.assign(6, 0.1f);
        frame.velocity.assign(6, -0.5f);
        funnel.begin_run(bench_meta());
        for (std::uint64_t s = 0; s < steps; ++s) {
            const double g0 = MPI_Wtime();
            fill_step(b, s, rank, ranks, rng);
            generate += MPI_Wtime() - g0;
            funnel.write_events(b);
            if ((s + 1) % gather == 0) {
                frame.time = b.events.back().time;
                funnel.write_frame(frame);
            }
        }
        funnel.end_run({});
    }
    const double wall = MPI_Wtime() - t0;
    double generate_max = 0;
    MPI_Reduce(&generate, &generate_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
    if (rank == 0) {
        const double total = static_cast<double>(steps * batch) * ranks;
        const auto bytes = std::filesystem::file_size(path);
        fmt::print("funnel ranks={} events={} wall_s={:.3f} write_s={:.3f} events_per_s={:.3e} "
                   "bytes_per_event={:.2f}\n",
                   ranks, static_cast<std::uint64_t>(total), wall, wall - generate_max,
                   total / (wall - generate_max), static_cast<double>(bytes) / total);
        if (!keep) {
            std::filesystem::remove(path);
        }
    }
    MPI_Finalize();
    return 0;
}
