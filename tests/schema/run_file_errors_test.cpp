// Run file refusals: foreign schema versions (the attribute rewritten with the raw HDF5 C API),
// missing and non-HDF5 files, time-order and id violations, unwritable paths. Each error must be
// of the documented type and name the file (and the version where one is involved).
#include "corrupt_runs.hpp"
#include "drumbeat/schema/energy_floor.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <hdf5.h>
#include <limits>

using namespace drumbeat::schema;
using Catch::Matchers::Contains;

namespace {

RunMeta tiny_meta() {
    return drumbeat::test::RunMetaBuilder()
        .run_id("ff00")
        .species({{"media", "media", "steel", 0.01, 7800.0}})
        .particles({0, 0})
        .build();
}

CollisionEvent event_at(double t) {
    CollisionEvent e{};
    e.time = t;
    e.energy_normal = 1e-6f;
    return e;
}

std::filesystem::path write_tiny(const std::string& name) {
    const auto path = drumbeat::test::fresh_temp_dir(name) / "run.h5";
    auto writer = RunFileWriter::create(path, tiny_meta());
    EventBatch batch;
    batch.events = {event_at(0.1), event_at(0.2)};
    writer.append_events(batch);
    writer.close();
    return path;
}

/// Rewrites /meta's schema_version through the C API (version < 0: delete the attribute).
void set_schema_version(const std::filesystem::path& path, int version) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t meta = H5Gopen2(file, "/meta", H5P_DEFAULT);
    REQUIRE(meta >= 0);
    if (version < 0) {
        REQUIRE(H5Adelete(meta, "schema_version") >= 0);
    } else {
        const hid_t attr = H5Aopen(meta, "schema_version", H5P_DEFAULT);
        REQUIRE(attr >= 0);
        const auto v = static_cast<std::uint32_t>(version);
        REQUIRE(H5Awrite(attr, H5T_NATIVE_UINT32, &v) >= 0);
        H5Aclose(attr);
    }
    H5Gclose(meta);
    REQUIRE(H5Fclose(file) >= 0);
}

} // namespace

TEST_CASE("Run file of another schema version is refused, naming both versions", "[unit]") {
    const auto path = write_tiny("version2");
    set_schema_version(path, 2);
    REQUIRE_THROWS_MATCHES(
        RunFileReader::open(path), drumbeat::SchemaMismatch,
        Catch::Matchers::Message("file " + path.string() +
                                 " has schema version 2; this drumbeat reads version 1"));
    set_schema_version(path, 1); // and the same file is accepted again
    CHECK(RunFileReader::open(path).event_count() == 2);
}

TEST_CASE("Run file without a schema version is refused", "[unit]") {
    const auto path = write_tiny("noversion");
    set_schema_version(path, -1);
    try {
        (void)RunFileReader::open(path);
        FAIL("no exception");
    } catch (const drumbeat::SchemaMismatch& e) {
        CHECK_THAT(e.what(), Contains(path.string()) && Contains("no schema version") &&
                                 Contains("reads version 1"));
    }
}

TEST_CASE("Missing and non-HDF5 run files give IoError naming the path", "[unit]") {
    const auto dir = drumbeat::test::fresh_temp_dir("notrun");
    const auto missing = dir / "absent.h5";
    try {
        (void)RunFileReader::open(missing);
        FAIL("no exception");
    } catch (const drumbeat::IoError& e) {
        CHECK_THAT(e.what(), Contains(missing.string()) && Contains("no such file"));
    }
    const auto text = dir / "text.h5";
    std::ofstream(text) << "this is not HDF5\n";
    try {
        (void)RunFileReader::open(text);
        FAIL("no exception");
    } catch (const drumbeat::IoError& e) {
        CHECK_THAT(e.what(), Contains(text.string()) && Contains("not an HDF5 file"));
    }
}

TEST_CASE("Run file writer refuses events out of time order and mixed ids", "[unit]") {
    const auto path = drumbeat::test::fresh_temp_dir("order") / "run.h5";
    auto writer = RunFileWriter::create(path, tiny_meta());
    EventBatch first;
    first.events = {event_at(1.0), event_at(2.0)};
    writer.append_events(first);

    EventBatch earlier;
    earlier.events = {event_at(1.5)};
    REQUIRE_THROWS_MATCHES(writer.append_events(earlier), drumbeat::SchemaMismatch,
                           Catch::Matchers::Predicate<std::exception>(
                               [](const std::exception& e) {
                                   return std::string(e.what()).find("non-decreasing time") !=
                                          std::string::npos;
                               },
                               "mentions non-decreasing time"));
    EventBatch unsorted;
    unsorted.events = {event_at(3.0), event_at(2.5)};
    REQUIRE_THROWS_AS(writer.append_events(unsorted), drumbeat::SchemaMismatch);

    EventBatch with_ids;
    with_ids.events = {event_at(3.0)};
    with_ids.ids = {{1, 2}};
    REQUIRE_THROWS_AS(writer.append_events(with_ids), drumbeat::SchemaMismatch);

    EventBatch same_time; // equal to the last time is allowed
    same_time.events = {event_at(2.0), event_at(2.0)};
    writer.append_events(same_time);
    writer.close();
    CHECK(RunFileReader::open(path).event_count() == 4);
}

TEST_CASE("Run file writer on an unwritable path fails at create with IoError", "[unit]") {
    const std::filesystem::path path = "/nonexistent-drumbeat-dir/sub/run.h5";
    try {
        (void)RunFileWriter::create(path, tiny_meta());
        FAIL("no exception");
    } catch (const drumbeat::IoError& e) {
        CHECK_THAT(e.what(), Contains(path.string()) && Contains("H5Fcreate"));
    }
}

TEST_CASE("Run file writer does not replace a run file another writer or a reader holds",
          "[unit]") {
    // Two runs given the same --out: the second used to remove the first's file and put its own
    // in place, and the first went on writing a file no longer in the directory (its run lost,
    // both exit 0).
    const auto path = drumbeat::test::fresh_temp_dir("in_use") / "run.h5";
    auto first = RunFileWriter::create(path, tiny_meta());
    EventBatch batch;
    batch.events = {event_at(1.0), event_at(2.0), event_at(3.0)};
    first.append_events(batch);
    first.flush();
    try {
        (void)RunFileWriter::create(path, tiny_meta());
        FAIL("no exception");
    } catch (const drumbeat::IoError& e) {
        CHECK_THAT(e.what(), Contains(path.string()) && Contains("open in another process"));
    }
    CHECK_THROWS_AS(RunFileWriter::check_not_in_use(path), drumbeat::IoError);
    first.close();
    CHECK(RunFileReader::open(path).event_count() == 3); // the first run's file, whole
    {
        const auto reader = RunFileReader::open(path);
        CHECK_THROWS_AS(RunFileWriter::create(path, tiny_meta()), drumbeat::IoError);
    }
    RunFileWriter::check_not_in_use(path); // nobody holds it now
    auto replaced = RunFileWriter::create(path, tiny_meta());
    replaced.close();
    CHECK(RunFileReader::open(path).event_count() == 0);
}

TEST_CASE("Run file writer refuses a frame of the wrong size", "[unit]") {
    const auto path = drumbeat::test::fresh_temp_dir("badframe") / "run.h5";
    auto writer = RunFileWriter::create(path, tiny_meta());
    Frame frame;
    frame.position.assign(9, 0.0f); // 3 particles, the run has 2
    frame.velocity.assign(9, 0.0f);
    REQUIRE_THROWS_AS(writer.append_frame(frame), drumbeat::SchemaMismatch);
}

TEST_CASE("Run file cut by a kill: the reader stops at the counts of the last flush", "[unit]") {
    // A SIGKILL between flushes can leave datasets extended past the last flush with nothing
    // written there (HDF5 evicts metadata from its cache at any time; seen in the recorder's
    // kill tests, 2026-12-17). Simulated here: a file flushed with 3 events, 2 frames and 2
    // ledger rows, then every column extended by the raw C API and complete = 0 kept.
    const auto path = drumbeat::test::fresh_temp_dir("cut_by_kill") / "run.h5";
    {
        auto writer = RunFileWriter::create(path, tiny_meta());
        EventBatch batch;
        batch.events = {event_at(0.1), event_at(0.2), event_at(0.3)};
        writer.append_events(batch);
        for (int f = 0; f < 2; ++f) {
            Frame frame;
            frame.time = 0.1 * (f + 1);
            frame.position = {0.01f, 0.02f, 0.03f, 0.04f, 0.05f, 0.06f};
            frame.velocity = {1, 2, 3, 4, 5, 6};
            writer.append_frame(frame);
            LedgerRecord row{};
            row.time = frame.time;
            writer.append_ledger(row);
        }
        writer.flush();
        // Destroyed without close(): complete stays 0 (as after a kill) and the counts are the
        // flush's; the destructor writes nothing more here (nothing is buffered).
    }
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const auto grow = [file](const char* name, hsize_t rows) {
        const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
        REQUIRE(d >= 0);
        const hid_t s = H5Dget_space(d);
        hsize_t dims[3] = {0, 0, 0};
        const int rank = H5Sget_simple_extent_dims(s, dims, nullptr);
        H5Sclose(s);
        REQUIRE(rank >= 1);
        dims[0] += rows;
        REQUIRE(H5Dset_extent(d, dims) >= 0);
        H5Dclose(d);
    };
    for (const char* c : {"time", "position", "pair", "energy", "energy_normal",
                          "energy_tangential", "energy_rolling", "impact_speed", "kind"}) {
        grow((std::string("/events/") + c).c_str(), 1000);
    }
    for (const char* c : {"/frames/time", "/frames/position", "/frames/velocity"}) {
        grow(c, 5);
    }
    for (const auto& c : kLedgerColumns) {
        grow((std::string("/ledger/") + std::string(c)).c_str(), 5);
    }
    H5Fclose(file);

    const auto reader = RunFileReader::open(path);
    CHECK_FALSE(reader.complete());
    CHECK(reader.event_count() == 3);
    CHECK(reader.frame_count() == 2);
    CHECK(reader.ledger().size() == 2);
    EventBatch got;
    reader.read_events(0, 3, event_columns::all, got);
    REQUIRE(got.events.size() == 3);
    CHECK(got.events[2].time == 0.3);
    CHECK(reader.read_frame(1).position[5] == 0.06f);
}

// ---- corrupt contents: every row a read delivers is checked ----------------------------------

namespace {

/// A complete run of `n` events at t = 0.01·(k + 1) s, pair 0, energy 1e-6 J, written in chunks
/// of 64 rows with an index entry every 16.
std::filesystem::path write_events_run(const std::string& name, int n) {
    const auto path = drumbeat::test::fresh_temp_dir(name) / "run.h5";
    auto writer = RunFileWriter::create(path, tiny_meta(), {64, 16, {}});
    EventBatch batch;
    for (int k = 0; k < n; ++k) {
        batch.events.push_back(event_at(0.01 * (k + 1)));
    }
    writer.append_events(batch);
    writer.close();
    return path;
}

using drumbeat::test::cut;
using drumbeat::test::poke;
using drumbeat::test::set_meta;

/// Reads the whole run by each path the analyzer uses (records, batches of records, column
/// batches); each must throw. Returns the first error's text.
std::string read_all_error(const std::filesystem::path& path) {
    const auto reader = RunFileReader::open(path);
    std::string first;
    const auto attempt = [&](const std::function<void()>& read) {
        try {
            read();
        } catch (const drumbeat::SchemaMismatch& e) {
            if (first.empty()) {
                first = e.what();
            }
            return;
        }
        FAIL("a read of the corrupt run did not throw");
    };
    attempt([&] {
        EventBatch b;
        reader.read_events(0, reader.event_count(), event_columns::analysis, b);
    });
    attempt([&] {
        reader.for_each_batch(
            0.0, 100.0, 7, [](const EventBatch&) {}, event_columns::analysis);
    });
    attempt([&] { reader.for_each_column_batch(0.0, 100.0, 7, [](const EventColumnBatch&) {}); });
    return first;
}

} // namespace

TEST_CASE("Run file with event times out of order is refused naming the row", "[unit]") {
    const auto path = write_events_run("corrupt_time", 100);
    poke(path, "/events/time", 40, 0.05, H5T_NATIVE_DOUBLE); // row 39 is at 0.40 s
    CHECK_THAT(read_all_error(path),
               Contains("/events/time row 40") && Contains("0.05") && Contains("before row 39"));
    // A window that reads only rows before the bad one still works.
    const auto reader = RunFileReader::open(path);
    CHECK(reader.for_each_column_batch(0.0, 0.2, 7, [](const EventColumnBatch&) {}) == 19);
}

TEST_CASE("Run file with a NaN event time is refused naming the row", "[unit]") {
    const auto path = write_events_run("corrupt_time_nan", 100);
    poke(path, "/events/time", 70, std::nan(""), H5T_NATIVE_DOUBLE);
    CHECK_THAT(read_all_error(path), Contains("/events/time row 70") && Contains("nan"));
}

TEST_CASE("Run file with a negative or NaN energy is refused naming the row", "[unit]") {
    const auto path = write_events_run("corrupt_energy", 100);
    SECTION("negative total") {
        poke(path, "/events/energy", 33, -140.8f, H5T_NATIVE_FLOAT);
        CHECK_THAT(read_all_error(path), Contains("/events/energy row 33") && Contains("-140.8"));
    }
    SECTION("NaN total") {
        poke(path, "/events/energy", 3, std::nanf(""), H5T_NATIVE_FLOAT);
        CHECK_THAT(read_all_error(path), Contains("/events/energy row 3") && Contains("nan"));
    }
    SECTION("negative part") {
        poke(path, "/events/energy_rolling", 5, -1.0f, H5T_NATIVE_FLOAT);
        EventBatch b;
        CHECK_THROWS_WITH(RunFileReader::open(path).read_events(0, 100, event_columns::all, b),
                          Contains("/events/energy_rolling row 5"));
    }
}

TEST_CASE("Run file with energies below 0 within the run's floors reads, below them it is refused",
          "[unit]") {
    // Real runs hold tangential parts of -8.6e-8 J and segment totals of -5.3e-9 J
    // (energy_floor.hpp); a reader must take them. The floors come from the file's /meta.
    const auto path = write_events_run("energy_floors", 100);
    const auto floors = drumbeat::schema::energy_floors(RunFileReader::open(path).meta());
    REQUIRE(floors.total < -1e-6);
    REQUIRE(floors.part < -1e-6);
    poke(path, "/events/energy_tangential", 7, -8.6e-8f, H5T_NATIVE_FLOAT);
    poke(path, "/events/energy_normal", 6, -2.4e-12f, H5T_NATIVE_FLOAT);
    poke(path, "/events/energy", 8, -5.3e-9f, H5T_NATIVE_FLOAT);
    poke(path, "/events/energy", 5, static_cast<float>(0.5 * floors.total), H5T_NATIVE_FLOAT);
    EventBatch b;
    CHECK_NOTHROW(RunFileReader::open(path).read_events(0, 100, event_columns::all, b));
    CHECK(b.size() == 100);
    CHECK_NOTHROW(RunFileReader::open(path).read_events(0, 100, event_columns::energy, b));
    SECTION("a total below its floor") {
        // Totals are checked where they are read: a read of the parts (event_columns::all) does
        // not read /events/energy, a read of the total does.
        poke(path, "/events/energy", 9, static_cast<float>(2.0 * floors.total), H5T_NATIVE_FLOAT);
        CHECK_THROWS_WITH(RunFileReader::open(path).read_events(0, 100, event_columns::energy, b),
                          Contains("/events/energy row 9") && Contains("floor"));
        CHECK_THAT(read_all_error(path), Contains("/events/energy row 9"));
    }
    SECTION("a part below its floor") {
        poke(path, "/events/energy_rolling", 9, static_cast<float>(2.0 * floors.part),
             H5T_NATIVE_FLOAT);
        CHECK_THROWS_WITH(RunFileReader::open(path).read_events(0, 100, event_columns::all, b),
                          Contains("/events/energy_rolling row 9") && Contains("floor"));
    }
}

TEST_CASE("Run file with a tiny negative impact speed reads, a negative one is refused", "[unit]") {
    // A 30-s paper run of an engine that did not clamp a grazing first touch holds
    // -2.4e-5 m/s (event_row_checks.hpp): readable, so that repack and replay take the run;
    // -0.5 m/s is no approach speed at all.
    const auto path = write_events_run("impact_speeds", 100);
    poke(path, "/events/impact_speed", 11, -2.4032113e-05f, H5T_NATIVE_FLOAT);
    EventBatch b;
    CHECK_NOTHROW(RunFileReader::open(path).read_events(0, 100, event_columns::all, b));
    CHECK(b.events[11].impact_speed == -2.4032113e-05f);
    poke(path, "/events/impact_speed", 12, -0.5f, H5T_NATIVE_FLOAT);
    CHECK_THROWS_WITH(RunFileReader::open(path).read_events(0, 100, event_columns::all, b),
                      Contains("/events/impact_speed row 12") && Contains("-0.5"));
}

TEST_CASE("Run file with a pair index outside /meta/pairs is refused naming the row", "[unit]") {
    const auto path = write_events_run("corrupt_pair", 100);
    poke(path, "/events/pair", 12, std::uint8_t{200}, H5T_NATIVE_UINT8);
    CHECK_THAT(read_all_error(path),
               Contains("/events/pair row 12") && Contains("200") && Contains("allowed: 0..1"));
}

TEST_CASE("Complete run file with a column shorter than /meta event_count is refused", "[unit]") {
    const auto path = write_events_run("corrupt_short", 100);
    cut(path, "/events/pair", 10);
    CHECK_THROWS_AS(RunFileReader::open(path), drumbeat::SchemaMismatch);
    CHECK_THROWS_WITH(RunFileReader::open(path),
                      Contains("/events/pair has 10 rows") && Contains("complete with 100 rows"));
}

TEST_CASE("Incomplete run file with unequal columns reads the shortest prefix", "[unit]") {
    // A killed writer (complete = 0) can leave columns of unequal lengths: its flushed prefix
    // is what every column holds.
    const auto path = write_events_run("short_incomplete", 100);
    cut(path, "/events/pair", 10);
    set_meta(path, "complete", std::uint8_t{0}, H5T_NATIVE_UINT8);
    const auto reader = RunFileReader::open(path);
    CHECK_FALSE(reader.complete());
    CHECK(reader.event_count() == 10);
    CHECK(reader.for_each_column_batch(0.0, 100.0, 7, [](const EventColumnBatch&) {}) == 10);
}

TEST_CASE("Complete run file with a short frame or ledger column is refused", "[unit]") {
    const auto path = drumbeat::test::fresh_temp_dir("corrupt_frames") / "run.h5";
    {
        auto writer = RunFileWriter::create(path, tiny_meta());
        for (int f = 0; f < 3; ++f) {
            Frame frame;
            frame.time = 0.1 * f;
            frame.position.assign(6, 0.0f);
            frame.velocity.assign(6, 0.0f);
            writer.append_frame(frame);
            LedgerRecord row{};
            row.time = frame.time;
            writer.append_ledger(row);
        }
        writer.close();
    }
    SECTION("frames") {
        cut(path, "/frames/velocity", 2);
        CHECK_THROWS_WITH(RunFileReader::open(path), Contains("/frames/velocity has 2 rows"));
    }
    SECTION("ledger") {
        cut(path, (std::string("/ledger/") + std::string(kLedgerColumns[3])).c_str(), 1);
        CHECK_THROWS_WITH(RunFileReader::open(path), Contains("has 1 rows"));
    }
}

TEST_CASE("Run file with a NaN drum diameter is refused at open", "[unit]") {
    const auto path = write_events_run("corrupt_drum", 10);
    set_meta(path, "drum_diameter", std::nan(""), H5T_NATIVE_DOUBLE);
    CHECK_THROWS_WITH(RunFileReader::open(path),
                      Contains("/meta drum_diameter is nan") && Contains("allowed: a finite"));
}

TEST_CASE("Run file whose time index disagrees with the times is refused", "[unit]") {
    const auto path = write_events_run("corrupt_index", 100);
    poke(path, "/events/index_time", 3, 0.55, H5T_NATIVE_DOUBLE); // row 48 is at 0.49 s
    const auto reader = RunFileReader::open(path);
    CHECK_THROWS_WITH(reader.for_each_column_batch(0.6, 0.7, 7, [](const EventColumnBatch&) {}),
                      Contains("/events/index_time entry 3"));
}

TEST_CASE("Run file reader finds a time out of order at every position of a block", "[unit]") {
    // The order check runs two rows at a time (SSE2) with a scalar tail: every position of an
    // odd-length block, first and last rows included, must be caught and named.
    const auto path = write_events_run("corrupt_time_positions", 21);
    const auto reader_of = [&] { return RunFileReader::open(path); };
    for (hsize_t row = 1; row < 21; ++row) {
        poke(path, "/events/time", row, 0.001, H5T_NATIVE_DOUBLE); // before every other row
        EventBatch b;
        INFO("row " << row);
        CHECK_THROWS_WITH(reader_of().read_events(0, 21, event_columns::time, b),
                          Contains(fmt::format("/events/time row {}:", row)));
        poke(path, "/events/time", row, 0.01 * static_cast<double>(row + 1), H5T_NATIVE_DOUBLE);
    }
    poke(path, "/events/time", 20, std::numeric_limits<double>::infinity(), H5T_NATIVE_DOUBLE);
    EventBatch b;
    CHECK_THROWS_WITH(reader_of().read_events(0, 21, event_columns::time, b),
                      Contains("/events/time row 20: time inf s"));
}
