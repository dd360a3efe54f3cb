// Run file writer: chunk layout on disk (checked with the raw C API) and, hidden, the write and
// read speed benchmark (run by hand: drumbeat_schema_tests "[.slow]").
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <hdf5.h>
#include <iostream>
#include <random>

using namespace drumbeat::schema;

namespace {

RunMeta bench_meta() {
    return drumbeat::test::RunMetaBuilder()
        .run_id("bench")
        .species({{"media", "media", "steel", 0.01, 7800.0},
                  {"abrasive", "abrasive", "glass", 0.004, 2500.0}})
        .build();
}

/// Chunk dimensions and fill settings of a dataset, read through the C API.
std::vector<hsize_t> chunk_of(const std::filesystem::path& path, const char* dataset) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t d = H5Dopen2(file, dataset, H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t dcpl = H5Dget_create_plist(d);
    std::vector<hsize_t> dims(3, 0);
    const int rank = H5Pget_chunk(dcpl, 3, dims.data());
    REQUIRE(rank >= 1);
    dims.resize(static_cast<std::size_t>(rank));
    CHECK(H5Pget_nfilters(dcpl) == 0); // no compression: h5py and h5dump need no plugin
    H5Pclose(dcpl);
    H5Dclose(d);
    H5Fclose(file);
    return dims;
}

} // namespace

TEST_CASE("Run file event columns are chunked by chunk_rows without filters", "[unit]") {
    const auto path = drumbeat::test::fresh_temp_dir("chunks") / "run.h5";
    {
        auto writer = RunFileWriter::create(path, bench_meta(), {1000, 100, Compression::none});
        EventBatch batch;
        batch.events.resize(10);
        batch.ids.resize(10);
        writer.append_events(batch);
        writer.close();
    }
    CHECK(chunk_of(path, "/events/time") == std::vector<hsize_t>{1000});
    CHECK(chunk_of(path, "/events/position") == std::vector<hsize_t>{1000, 3});
    CHECK(chunk_of(path, "/events/ids") == std::vector<hsize_t>{1000, 2});
    CHECK(chunk_of(path, "/events/kind") == std::vector<hsize_t>{1000});
}

TEST_CASE("Run file write and read speed (benchmark)", "[.slow]") {
    constexpr std::size_t kEvents = 20'000'000;
    constexpr std::size_t kBatch = 1000;
    const auto path = drumbeat::test::fresh_temp_dir("bench") / "run.h5";
    const bool with_ids = GENERATE(false, true);
    // Precomputed batches (random positions, energies) so the timing is the writer's alone.
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<EventBatch> batches(64);
    double t = 0;
    for (auto& b : batches) {
        b.events.resize(kBatch);
        for (auto& e : b.events) {
            e = CollisionEvent{};
            e.position[0] = u(rng);
            e.position[1] = u(rng);
            e.position[2] = u(rng);
            e.energy_normal = u(rng);
            e.energy_tangential = u(rng);
            e.energy_rolling = u(rng);
            e.impact_speed = u(rng);
            e.pair = static_cast<std::uint8_t>(u(rng) * 5);
        }
        if (with_ids) {
            b.ids.assign(kBatch, EventIds{1, 2});
        }
    }
    const auto start = std::chrono::steady_clock::now();
    {
        auto writer = RunFileWriter::create(path, bench_meta(), {65536, 8192, Compression::none});
        for (std::size_t k = 0; k < kEvents / kBatch; ++k) {
            EventBatch& b = batches[k % batches.size()];
            for (auto& e : b.events) {
                e.time = t; // times must rise across reused batches
                t += 1e-7;
            }
            writer.append_events(b);
            if (k % 100 == 99) {
                writer.flush(); // every 100,000 events, as the recorder does
            }
        }
        writer.close();
    }
    const double write_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto bytes = std::filesystem::file_size(path);

    const auto reader = RunFileReader::open(path);
    REQUIRE(reader.event_count() == kEvents);
    std::uint64_t n = 0;
    auto read_start = std::chrono::steady_clock::now();
    reader.for_each_batch(
        -1.0, 1e9, 65536, [&](const EventBatch& b) { n += b.size(); }, event_columns::analysis);
    const double read_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
    REQUIRE(n == kEvents);
    n = 0;
    read_start = std::chrono::steady_clock::now();
    reader.for_each_batch(-1.0, 1e9, 65536, [&](const EventBatch& b) { n += b.size(); });
    const double read_all_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();

    std::cout << "run file bench (" << (with_ids ? "with" : "without") << " ids): " << kEvents
              << " events, write " << kEvents / write_s / 1e6 << " M events/s, "
              << static_cast<double>(bytes) / kEvents << " bytes/event on disk, read (analysis "
              << "columns) " << kEvents / read_s / 1e6 << " M events/s, read (all) "
              << kEvents / read_all_s / 1e6 << " M events/s\n";
    std::filesystem::remove(path);
    CHECK(kEvents / write_s > 1e6); // a sanity floor; the target (10 M/s) is reported, not gated
}
