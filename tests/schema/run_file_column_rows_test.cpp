// RunFileReader::read_column_rows (h5_chunk_reader.hpp): the rows of every compression setting,
// read chunk by chunk and decoded outside HDF5, equal the events written (synthetic_run.hpp),
// for ranges that start and end inside chunks, cross them and end at the last, partial one;
// several threads reading one reader at once get the same rows.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/schema/compression.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cstring>
#include <hdf5.h>
#include <thread>

using namespace drumbeat;
using namespace drumbeat::schema;

namespace {

constexpr std::uint64_t kSeed = 23;
constexpr std::size_t kParticles = 30;
constexpr std::uint64_t kEvents = 12345;
constexpr std::uint64_t kChunk = 1000;

std::filesystem::path write_run(Compression c, const std::string& name) {
    const auto path = test::fresh_temp_dir("column-rows-" + name) / "run.h5";
    RunFileWriterOptions options;
    options.chunk_rows = kChunk;
    options.index_stride = 300;
    options.compression = c;
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles), options);
    for (std::uint64_t i = 0; i < kEvents; i += 2000) {
        writer.append_events(test::synthetic_batch(
            kSeed, i, std::min<std::uint64_t>(2000, kEvents - i), false, kParticles));
    }
    writer.close();
    return path;
}

/// Rows of [row0, row0 + n) of `batch` that differ in any bit from the events written.
std::uint64_t wrong_rows(const EventColumnBatch& batch, std::uint64_t row0, std::size_t n) {
    std::uint64_t bad = batch.size() == n ? 0 : 1;
    for (std::size_t k = 0; k < n && bad == 0; ++k) {
        const CollisionEvent e = test::synthetic_event(kSeed, row0 + k);
        const float energy = e.energy();
        const bool same = std::memcmp(&batch.time[k], &e.time, sizeof(double)) == 0 &&
                          std::memcmp(&batch.position[3 * k], e.position, 3 * sizeof(float)) == 0 &&
                          batch.pair[k] == e.pair &&
                          std::memcmp(&batch.energy[k], &energy, sizeof(float)) == 0;
        bad += same ? 0 : 1;
    }
    return bad;
}

/// Stored bytes of the first chunk of dataset `name`.
hsize_t first_chunk_bytes(const std::filesystem::path& path, const char* name) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hsize_t offset[1] = {0};
    hsize_t bytes = 0;
    CHECK(H5Dget_chunk_storage_size(d, offset, &bytes) >= 0);
    H5Dclose(d);
    H5Fclose(file);
    return bytes;
}

} // namespace

TEST_CASE("Column rows: every compression setting reads back bit for bit chunk by chunk",
          "[unit]") {
    const auto name = GENERATE(from_range(compression_names()));
    const Compression c = *parse_compression(name);
    INFO("compression " << name);
    if (!compression_unavailable(c).empty()) {
        WARN("skipped, filter unavailable: " << compression_unavailable(c));
        return;
    }
    const auto path = write_run(c, name);
    if (c == Compression::lz4) {
        // The time column really is LZ4-compressed: the decoder, not the raw-block copy, runs.
        CHECK(first_chunk_bytes(path, "/events/time") < kChunk * sizeof(double));
    }
    const auto reader = RunFileReader::open(path);
    REQUIRE(reader.event_count() == kEvents);
    ColumnReadBuffers buffers;
    EventColumnBatch batch;
    const std::vector<std::pair<std::uint64_t, std::size_t>> ranges = {
        {0, kEvents}, {0, 1000}, {1, 998}, {999, 2}, {2500, 7000}, {12000, 345}, {12344, 1}};
    for (const auto& [row0, n] : ranges) {
        INFO("rows " << row0 << " + " << n);
        reader.read_column_rows(row0, n, batch, buffers);
        CHECK(wrong_rows(batch, row0, n) == 0);
    }
    CHECK_THROWS_AS(reader.read_column_rows(kEvents - 1, 2, batch, buffers), IoError);
}

TEST_CASE("Column rows: four threads reading one reader at once get their own rows", "[unit]") {
    const auto path = write_run(Compression::lz4, "threads");
    const auto reader = RunFileReader::open(path);
    std::vector<std::uint64_t> bad(4, 0);
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < bad.size(); ++t) {
        pool.emplace_back([&, t] {
            ColumnReadBuffers buffers;
            EventColumnBatch batch;
            for (int round = 0; round < 20; ++round) {
                const std::uint64_t row0 =
                    (t * 2917 + static_cast<std::uint64_t>(round) * 613) % (kEvents - 1500);
                reader.read_column_rows(row0, 1500, batch, buffers);
                bad[t] += wrong_rows(batch, row0, 1500);
            }
        });
    }
    for (auto& th : pool) {
        th.join();
    }
    CHECK(bad == std::vector<std::uint64_t>(4, 0));
}
