// mpi_phdf5_bench: the twin of mpi_funnel_bench.cpp, written with parallel HDF5 (Debian
// libhdf5-openmpi-dev) instead of the funnel: at each gather point every rank extends the nine
// event columns of the run-file layout (docs/HDF5_LAYOUT.md, 65,536-row chunks) and writes its
// own slice of rows collectively (MPI-IO, H5FD_MPIO_COLLECTIVE). The rows of one gather are then
// in rank order, not in time order: the schema's time order would need a distributed sort on
// top, so this is a lower bound on what a parallel writer of the schema costs. Built and run by
// tools/bench/mpi_write_bench.sh (it needs the MPI build of HDF5, which the project does not
// link). Not a timed test.
//
//   mpirun -n R mpi_phdf5_bench [--events N (per rank)] [--batch B] [--gather G] [--dir DIR]
//          [--independent (H5FD_MPIO_INDEPENDENT writes instead of collective ones)]
//
// The same events as mpi_funnel_bench (B per rank per step, a gather every G steps). Rank 0
// prints wall time from file creation to close, events/s over all ranks, bytes/event on disk.
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <hdf5.h>
#include <mpi.h>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

constexpr hsize_t kChunkRows = 65536;

/// The event columns of one gather (what the funnel carries as CollisionEvent records).
struct Columns {
    std::vector<double> time;
    std::vector<float> position; // n × 3
    std::vector<std::uint8_t> pair;
    std::vector<float> energy, normal, tangential, rolling, speed;
    std::vector<std::uint8_t> kind;
    void resize(std::size_t n) {
        time.resize(n);
        position.resize(3 * n);
        pair.resize(n);
        energy.resize(n);
        normal.resize(n);
        tangential.resize(n);
        rolling.resize(n);
        speed.resize(n);
        kind.resize(n);
    }
};

void fill(Columns& c, std::uint64_t first_step, std::size_t batch, std::size_t steps, int rank,
          int ranks, std::mt19937& rng) {
    constexpr double kDt = 1e-8;
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (std::size_t m = 0; m < batch * steps; ++m) {
        c.time[m] =
            (static_cast<double>(first_step * batch + m) + static_cast<double>(rank) / ranks) * kDt;
        c.position[3 * m] = 0.4f * u(rng) - 0.2f;
        c.position[3 * m + 1] = 0.4f * u(rng) - 0.2f;
        c.position[3 * m + 2] = 0.4f * u(rng);
        c.normal[m] = 1e-5f * u(rng);
        c.tangential[m] = 1e-6f * u(rng);
        c.rolling[m] = 1e-7f * u(rng);
        c.energy[m] = (c.normal[m] + c.tangential[m]) + c.rolling[m];
        c.speed[m] = u(rng);
        c.pair[m] = static_cast<std::uint8_t>(u(rng) * 2.99f);
        c.kind[m] = u(rng) < 0.2f ? 1 : 0;
    }
}

struct Column {
    const char* name;
    hid_t type;
    hsize_t width;
    hid_t set = -1;
};

} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0;
    int ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    std::uint64_t events = 4'000'000;
    std::size_t batch = 512;
    std::size_t gather = 128;
    std::filesystem::path dir = std::filesystem::temp_directory_path();
    bool independent = false;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--independent") {
            independent = true;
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
                std::fprintf(stderr, "mpi_phdf5_bench: unknown option %s\n", a.c_str());
            }
            MPI_Finalize();
            return 2;
        }
    }
    long pid = static_cast<long>(::getpid());
    MPI_Bcast(&pid, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    const std::string path = (dir / ("mpi_phdf5_bench_" + std::to_string(pid) + ".h5")).string();

    std::mt19937 rng(1234u + static_cast<unsigned>(rank));
    const std::uint64_t steps = (events + batch - 1) / batch;
    Columns c;
    MPI_Barrier(MPI_COMM_WORLD);
    const double t0 = MPI_Wtime();
    double generate = 0;

    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fapl_mpio(fapl, MPI_COMM_WORLD, MPI_INFO_NULL);
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    const hid_t group = H5Gcreate2(file, "events", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    std::array<Column, 9> cols{{{"time", H5T_IEEE_F64LE, 1},
                                {"position", H5T_IEEE_F32LE, 3},
                                {"pair", H5T_STD_U8LE, 1},
                                {"energy", H5T_IEEE_F32LE, 1},
                                {"energy_normal", H5T_IEEE_F32LE, 1},
                                {"energy_tangential", H5T_IEEE_F32LE, 1},
                                {"energy_rolling", H5T_IEEE_F32LE, 1},
                                {"impact_speed", H5T_IEEE_F32LE, 1},
                                {"kind", H5T_STD_U8LE, 1}}};
    std::size_t ncols = 0;
    for (auto& col : cols) {
        const hsize_t dims[2] = {0, col.width};
        const hsize_t maxdims[2] = {H5S_UNLIMITED, col.width};
        const hsize_t chunk[2] = {kChunkRows, col.width};
        const int rk = col.width == 1 ? 1 : 2;
        const hid_t space = H5Screate_simple(rk, dims, maxdims);
        const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
        H5Pset_chunk(dcpl, rk, chunk);
        col.set = H5Dcreate2(group, col.name, col.type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
        H5Pclose(dcpl);
        H5Sclose(space);
        ++ncols;
    }
    const hid_t dxpl = H5Pcreate(H5P_DATASET_XFER);
    H5Pset_dxpl_mpio(dxpl, independent ? H5FD_MPIO_INDEPENDENT : H5FD_MPIO_COLLECTIVE);
    hsize_t rows = 0;
    for (std::uint64_t s = 0; s < steps; s += gather) {
        const std::size_t n_steps =
            static_cast<std::size_t>(std::min<std::uint64_t>(gather, steps - s));
        const std::size_t n = n_steps * batch;
        c.resize(n);
        const double g0 = MPI_Wtime();
        fill(c, s, batch, n_steps, rank, ranks, rng);
        generate += MPI_Wtime() - g0;
        unsigned long long mine = n;
        unsigned long long before = 0;
        unsigned long long total = 0;
        MPI_Exscan(&mine, &before, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
        MPI_Allreduce(&mine, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
        if (rank == 0) {
            before = 0;
        }
        const void* data[9] = {c.time.data(),    c.position.data(), c.pair.data(),
                               c.energy.data(),  c.normal.data(),   c.tangential.data(),
                               c.rolling.data(), c.speed.data(),    c.kind.data()};
        const hid_t mem_types[9] = {H5T_NATIVE_DOUBLE, H5T_NATIVE_FLOAT, H5T_NATIVE_UINT8,
                                    H5T_NATIVE_FLOAT,  H5T_NATIVE_FLOAT, H5T_NATIVE_FLOAT,
                                    H5T_NATIVE_FLOAT,  H5T_NATIVE_FLOAT, H5T_NATIVE_UINT8};
        for (std::size_t k = 0; k < ncols; ++k) {
            const hsize_t w = cols[k].width;
            const int rk = w == 1 ? 1 : 2;
            const hsize_t extent[2] = {rows + total, w};
            H5Dset_extent(cols[k].set, extent);
            const hid_t fspace = H5Dget_space(cols[k].set);
            const hsize_t start[2] = {rows + before, 0};
            const hsize_t count[2] = {n, w};
            H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
            const hid_t mspace = H5Screate_simple(rk, count, nullptr);
            H5Dwrite(cols[k].set, mem_types[k], mspace, fspace, dxpl, data[k]);
            H5Sclose(mspace);
            H5Sclose(fspace);
        }
        rows += total;
    }
    H5Pclose(dxpl);
    for (std::size_t k = 0; k < ncols; ++k) {
        H5Dclose(cols[k].set);
    }
    H5Gclose(group);
    H5Fclose(file);
    H5Pclose(fapl);
    const double wall = MPI_Wtime() - t0;
    double generate_max = 0;
    MPI_Reduce(&generate, &generate_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
    if (rank == 0) {
        const double total = static_cast<double>(rows);
        const auto bytes = std::filesystem::file_size(path);
        std::printf("%s ranks=%d events=%llu wall_s=%.3f write_s=%.3f events_per_s=%.3e "
                    "bytes_per_event=%.2f\n",
                    independent ? "phdf5-independent" : "phdf5", ranks,
                    static_cast<unsigned long long>(rows), wall, wall - generate_max,
                    total / (wall - generate_max), static_cast<double>(bytes) / total);
        std::filesystem::remove(path);
    }
    MPI_Finalize();
    return 0;
}
