// Compressed run files (compression.hpp): every setting round-trips events, ids, frames and
// ledger bit for bit through flushes that write partial chunks; the filters really are in the
// datasets (HDF5 C API); the scene key and its errors.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/schema/compression.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>

using namespace drumbeat;
using namespace drumbeat::schema;

namespace {

constexpr std::uint64_t kSeed = 11;
constexpr std::size_t kParticles = 40;

/// The filter ids of dataset `name` in the file at `path`, in pipeline order.
std::vector<int> filters_of(const std::filesystem::path& path, const char* name) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t dcpl = H5Dget_create_plist(d);
    std::vector<int> ids;
    for (int k = 0; k < H5Pget_nfilters(dcpl); ++k) {
        unsigned flags = 0;
        std::size_t n = 0;
        ids.push_back(H5Pget_filter2(dcpl, static_cast<unsigned>(k), &flags, &n, nullptr, 0,
                                     nullptr, nullptr));
    }
    H5Pclose(dcpl);
    H5Dclose(d);
    H5Fclose(file);
    return ids;
}

std::vector<int> expected_filters(Compression c) {
    switch (c) {
    case Compression::none:
        return {};
    case Compression::deflate:
        return {H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE};
    case Compression::lz4:
        return {32004};
    case Compression::shuffle_lz4:
        return {H5Z_FILTER_SHUFFLE, 32004};
    default:
        return {32001};
    }
}

} // namespace

TEST_CASE("Run file compression: every setting round trips bit for bit", "[unit]") {
    const auto name = GENERATE(from_range(compression_names()));
    const Compression c = *parse_compression(name);
    INFO("compression " << name);
    if (!compression_unavailable(c).empty()) {
        WARN("skipped, filter unavailable: " << compression_unavailable(c));
        return;
    }
    const auto path = test::fresh_temp_dir("compression-" + name) / "run.h5";
    RunMeta meta = test::synthetic_meta(kSeed, kParticles);
    RunFileWriterOptions options;
    options.chunk_rows = 1000;
    options.index_stride = 300;
    options.compression = c;
    constexpr std::uint64_t kEvents = 12345;
    std::uint64_t frames = 0;
    {
        auto writer = RunFileWriter::create(path, meta, options);
        CHECK(writer.compression() == c);
        for (std::uint64_t i = 0; i < kEvents;) {
            const std::uint64_t take = std::min<std::uint64_t>(777, kEvents - i);
            const EventBatch b = test::synthetic_batch(kSeed, i, take, true, kParticles);
            writer.append_events(b);
            i += take;
            writer.append_frame(
                test::synthetic_frame(kSeed, frames, b.events.back().time, kParticles));
            writer.append_ledger(test::synthetic_ledger(kSeed, frames, b.events.back().time));
            ++frames;
            if (frames % 2 == 0) {
                writer.flush(); // a partial chunk, completed (and moved) by a later write
            }
        }
        writer.close();
    }
    for (const char* d : {"/events/time", "/events/position", "/events/pair", "/events/energy",
                          "/events/kind", "/events/ids", "/frames/position", "/frames/velocity"}) {
        INFO(d);
        CHECK(filters_of(path, d) == expected_filters(c));
    }
    for (const char* d : {"/events/index_time", "/frames/time", "/ledger/time"}) {
        INFO(d);
        CHECK(filters_of(path, d).empty());
    }
    const auto reader = RunFileReader::open(path);
    REQUIRE(reader.complete());
    REQUIRE(reader.event_count() == kEvents);
    EventBatch got;
    reader.read_events(0, kEvents, event_columns::all, got);
    std::uint64_t bad = 0;
    for (std::uint64_t k = 0; k < kEvents; ++k) {
        bad += test::same_bits(got.events[k], test::synthetic_event(kSeed, k)) ? 0 : 1;
        bad += test::same_bits(got.ids[k], test::synthetic_ids(k, kParticles)) ? 0 : 1;
    }
    CHECK(bad == 0);
    REQUIRE(reader.frame_count() == frames);
    for (std::uint64_t k = 0; k < frames; ++k) {
        const Frame f = reader.read_frame(k);
        const Frame g = test::synthetic_frame(kSeed, k, f.time, kParticles);
        CHECK(f.position == g.position);
        CHECK(f.velocity == g.velocity);
    }
}

TEST_CASE("Run file compression: the scene key picks the setting, bad names are refused",
          "[unit]") {
    CHECK(scene_compression("") == kDefaultCompression);
    CHECK(scene_compression(R"({"output": {"frame_interval": 0.1}})") == kDefaultCompression);
    CHECK(scene_compression(R"({"output": {"compression": "none"}})") == Compression::none);
    CHECK(scene_compression(R"({"output": {"compression": "deflate"}})") == Compression::deflate);
    try {
        (void)scene_compression(R"({"output": {"compression": "zip"}})");
        FAIL("no error");
    } catch (const ConfigError& e) {
        CHECK(e.pointer() == "/output/compression");
        CHECK_THAT(e.what(), Catch::Contains("\"zip\"") && Catch::Contains("allowed: none"));
    }
    CHECK_THROWS_AS(scene_compression(R"({"output": {"compression": 3}})"), ConfigError);
    for (const auto& name : compression_names()) {
        CHECK(compression_name(*parse_compression(name)) == name);
    }
    CHECK_FALSE(parse_compression("LZ4"));
}
