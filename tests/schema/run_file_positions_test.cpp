// A NaN or infinite coordinate in /events/position or /frames/position is refused by every read
// naming the dataset, the row and the coordinate. Before, an event at NaN fell outside every
// grid cell (an "outside" count one higher, the maps silently short of it) and a frame particle
// at NaN went into the segregation and mixing indices.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <hdf5.h>
#include <limits>

using namespace drumbeat::schema;
using Catch::Matchers::Contains;

namespace {

constexpr int kEvents = 100;
constexpr std::uint32_t kParticles = 4;

/// kEvents events at t = 0.01 (k + 1) s at (0.01, 0.02, 0.03) m, and 3 frames at t = 0.1 f s,
/// written in chunks of 16 rows.
std::filesystem::path write_run(const std::string& name) {
    const auto path = drumbeat::test::fresh_temp_dir(name) / "run.h5";
    const auto meta = drumbeat::test::RunMetaBuilder()
                          .run_id("cd02")
                          .species({{"media", "media", "steel", 0.01, 7800.0}})
                          .particles(std::vector<std::uint8_t>(kParticles, 0))
                          .build();
    auto writer = RunFileWriter::create(path, meta, {16, 8, {}});
    EventBatch batch;
    for (int k = 0; k < kEvents; ++k) {
        CollisionEvent e{};
        e.time = 0.01 * (k + 1);
        e.position[0] = 0.01f;
        e.position[1] = 0.02f;
        e.position[2] = 0.03f;
        e.energy_normal = 1e-6f;
        batch.events.push_back(e);
    }
    writer.append_events(batch);
    for (int f = 0; f < 3; ++f) {
        Frame frame;
        frame.time = 0.1 * f;
        frame.position.assign(3 * kParticles, 0.01f);
        frame.velocity.assign(3 * kParticles, 0.0f);
        writer.append_frame(frame);
    }
    writer.close();
    return path;
}

/// Overwrites one float of a 2-D (events) or 3-D (frames) dataset at `at`.
void poke(const std::filesystem::path& path, const char* name, std::vector<hsize_t> at,
          float value) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t space = H5Dget_space(d);
    const std::vector<hsize_t> one(at.size(), 1);
    REQUIRE(H5Sselect_hyperslab(space, H5S_SELECT_SET, at.data(), nullptr, one.data(), nullptr) >=
            0);
    const hsize_t n = 1;
    const hid_t mem = H5Screate_simple(1, &n, nullptr);
    REQUIRE(H5Dwrite(d, H5T_NATIVE_FLOAT, mem, space, H5P_DEFAULT, &value) >= 0);
    H5Sclose(mem);
    H5Sclose(space);
    H5Dclose(d);
    REQUIRE(H5Fclose(file) >= 0);
}

std::string error_of(const std::function<void()>& read) {
    try {
        read();
    } catch (const drumbeat::SchemaMismatch& e) {
        return e.what();
    }
    FAIL("the read of the corrupt run did not throw");
    return {};
}

} // namespace

TEST_CASE("An event position that is NaN or infinite is refused naming the row", "[unit]") {
    const auto path = write_run("event_position");
    const float bad =
        GENERATE(std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::infinity());
    poke(path, "/events/position", {37, 1}, bad);
    const auto reader = RunFileReader::open(path);
    const std::vector<std::function<void()>> reads{
        [&] {
            EventBatch b;
            reader.read_events(0, kEvents, event_columns::analysis, b);
        },
        [&] { reader.for_each_column_batch(0.0, 10.0, 7, [](const EventColumnBatch&) {}); },
        [&] {
            EventColumnBatch b;
            ColumnReadBuffers buffers;
            reader.read_column_rows(0, kEvents, b, buffers);
        },
    };
    for (const auto& read : reads) {
        CHECK_THAT(error_of(read), Contains(path.string()) &&
                                       Contains("/events/position row 37: coordinate y is") &&
                                       Contains("allowed: finite positions"));
    }
    // Rows before it still read, and a read without positions does not look at them.
    EventBatch head;
    reader.read_events(0, 37, event_columns::analysis, head);
    CHECK(head.size() == 37);
    EventBatch times;
    reader.read_events(0, kEvents, event_columns::energy, times);
    CHECK(times.size() == kEvents);
}

TEST_CASE("A frame position that is NaN is refused naming the frame and the particle", "[unit]") {
    const auto path = write_run("frame_position");
    poke(path, "/frames/position", {2, 3, 2}, std::numeric_limits<float>::quiet_NaN());
    const auto reader = RunFileReader::open(path);
    CHECK(reader.read_frame(1).particle_count() == kParticles);
    CHECK_THAT(error_of([&] { (void)reader.read_frame(2); }),
               Contains("/frames/position frame 2 (t = 0.2 s), particle row 3: coordinate z is "
                        "nan"));
}
