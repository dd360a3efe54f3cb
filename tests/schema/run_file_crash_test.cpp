// What a SIGKILL leaves of a run file, deterministically (docs/HDF5_LAYOUT.md "Crash safety"): a
// killed process loses nothing it handed to write(), and HDF5's sec2 driver keeps no buffer of its
// own, so a byte copy of the file taken while the writer holds it open is exactly what a kill at
// that moment leaves. The copy must open, say complete = 0 and hold exactly the rows of the last
// flush (or none, before the first), bit for bit.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/schema/compression.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_repack.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "test_paths.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <hdf5.h>
#include <string>
#include <vector>

using namespace drumbeat;
using namespace drumbeat::schema;

namespace {

constexpr std::uint64_t kSeed = 5;
constexpr std::size_t kParticles = 16;

struct Counts {
    std::uint64_t events = 0;
    std::uint64_t frames = 0;
};

/// Rows (first dimension) of dataset `name` in `file`, as the file's metadata says.
hsize_t rows_of(hid_t file, const char* name) {
    const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t s = H5Dget_space(d);
    hsize_t dims[3] = {0, 0, 0};
    H5Sget_simple_extent_dims(s, dims, nullptr);
    H5Sclose(s);
    H5Dclose(d);
    return dims[0];
}

/// /events attribute chunk_rows.
hsize_t chunk_rows_of(hid_t file) {
    const hid_t a = H5Aopen_by_name(file, "/events", "chunk_rows", H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(a >= 0);
    std::uint64_t c = 0;
    H5Aread(a, H5T_NATIVE_UINT64, &c);
    H5Aclose(a);
    return c;
}

/// The metadata on disk is that of the last flush: no column is extended past the counts (an
/// extent past them is harmless to the reader, which stops at the counts, but shows that HDF5
/// wrote metadata between flushes, which can also be a B-tree node the old metadata does not
/// match). A compressed file's event columns hold the whole chunks of the last flush, and its
/// event tail (/events_tail, chunk_rows rows) the rest.
void check_extents(const std::filesystem::path& copy, Counts want) {
    const hid_t file = H5Fopen(copy.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const bool tailed = H5Lexists(file, "/events_tail", H5P_DEFAULT) > 0;
    const hsize_t chunk = chunk_rows_of(file);
    for (const char* c : {"time", "position", "kind", "ids"}) {
        const std::string column = std::string("/events/") + c;
        if (H5Lexists(file, column.c_str(), H5P_DEFAULT) > 0) {
            INFO(column);
            CHECK(rows_of(file, column.c_str()) ==
                  (tailed ? want.events / chunk * chunk : want.events));
            if (tailed) {
                const std::string t = std::string("/events_tail/") + c;
                CHECK(rows_of(file, t.c_str()) == chunk);
            }
        }
    }
    for (const char* c : {"/frames/time", "/frames/position", "/ledger/time"}) {
        INFO(c);
        CHECK(rows_of(file, c) == want.frames);
    }
    H5Fclose(file);
}

/// Copies `path` as it is on disk now and checks the copy against the generator; the extents
/// too (check_extents) unless `extents` is false (inside a flush, when the whole chunks written
/// since the last are on disk and the counts not yet).
void check_snapshot(const std::filesystem::path& path, const std::string& name, Counts want,
                    bool extents = true) {
    const auto copy = path.parent_path() / (name + ".h5");
    std::filesystem::copy_file(path, copy, std::filesystem::copy_options::overwrite_existing);
    INFO("snapshot " << name << ": expecting " << want.events << " events, " << want.frames
                     << " frames");
    const auto reader = RunFileReader::open(copy); // throws if the copy does not open
    if (extents) {
        check_extents(copy, want);
    }
    CHECK_FALSE(reader.complete());
    REQUIRE(reader.event_count() == want.events);
    REQUIRE(reader.frame_count() == want.frames);
    REQUIRE(reader.ledger().size() == want.frames);
    EventBatch got;
    std::uint64_t bad = 0;
    for (std::uint64_t row = 0; row < want.events; row += 50000) {
        const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(50000, want.events - row));
        reader.read_events(row, n, event_columns::all, got);
        for (std::size_t k = 0; k < n; ++k) {
            bad += test::same_bits(got.events[k], test::synthetic_event(kSeed, row + k)) ? 0 : 1;
            bad += test::same_bits(got.ids[k], test::synthetic_ids(row + k, kParticles)) ? 0 : 1;
        }
    }
    CHECK(bad == 0);
    // The chunk-wise reader of the replay (read_column_rows), in uneven pieces.
    EventColumnBatch columns;
    ColumnReadBuffers buffers;
    std::uint64_t bad_columns = 0;
    for (std::uint64_t row = 0; row < want.events; row += 7001) {
        const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(7001, want.events - row));
        reader.read_column_rows(row, n, columns, buffers);
        for (std::size_t k = 0; k < n; ++k) {
            const CollisionEvent e = test::synthetic_event(kSeed, row + k);
            bad_columns +=
                test::same_bits(columns.time[k], e.time) &&
                        test::same_bits(columns.pair[k], e.pair) &&
                        test::same_bits(columns.energy[k], e.energy()) &&
                        std::memcmp(&columns.position[3 * k], e.position, sizeof(e.position)) == 0
                    ? 0
                    : 1;
        }
    }
    CHECK(bad_columns == 0);
    for (std::uint64_t k = 0; k < want.frames; ++k) {
        const Frame f = reader.read_frame(k);
        const Frame g = test::synthetic_frame(kSeed, k, f.time, kParticles);
        CHECK(f.position == g.position);
        CHECK(f.velocity == g.velocity);
    }
}

/// Appends events [first, first + n) in batches of 4,096 and one frame + ledger row per 20,000.
void append(RunFileWriter& w, std::uint64_t first, std::uint64_t n, std::uint64_t& frames) {
    for (std::uint64_t i = first; i < first + n;) {
        const std::uint64_t boundary = (i / 20000 + 1) * 20000;
        const std::uint64_t take = std::min({std::uint64_t{4096}, first + n - i, boundary - i});
        const EventBatch b = test::synthetic_batch(kSeed, i, take, true, kParticles);
        w.append_events(b);
        i += take;
        if (i == boundary) {
            const double t = b.events.back().time;
            w.append_frame(test::synthetic_frame(kSeed, frames, t, kParticles));
            w.append_ledger(test::synthetic_ledger(kSeed, frames, t));
            ++frames;
        }
    }
}

} // namespace

TEST_CASE("Run file killed right after create: opens, incomplete, empty", "[unit]") {
    const auto dir = test::fresh_temp_dir("crash_create");
    const auto path = dir / "run.h5";
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles));
    check_snapshot(path, "created", {});
    CHECK_FALSE(std::filesystem::exists(dir / "run.h5.part"));
}

TEST_CASE("Run file killed before its first flush: opens, incomplete, empty", "[unit]") {
    const auto dir = test::fresh_temp_dir("crash_unflushed");
    const auto path = dir / "run.h5";
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles));
    std::uint64_t frames = 0;
    append(writer, 0, 150000, frames); // two whole chunks of 65,536 written, frames, ledger rows
    check_snapshot(path, "unflushed", {});
}

TEST_CASE("Run file killed between flushes: exactly the last flush, even with small chunks",
          "[unit]") {
    // Chunks of 32 rows make the chunk indexes grow by about 11 B-tree entries per 32 events:
    // 300,000 events between two flushes give more new metadata than HDF5's default 2 MiB
    // metadata cache holds, which then writes (evicts) entries between flushes unless told not to.
    // With LZ4 too: the writer reopens the file past 1 MiB of metadata, its event tail with it.
    const std::string name = GENERATE(as<std::string>(), "none", "lz4");
    const Compression z = *parse_compression(name);
    if (!compression_unavailable(z).empty()) {
        return;
    }
    INFO("compression " << name);
    const auto dir = test::fresh_temp_dir("crash_between_" + name);
    const auto path = dir / "run.h5";
    RunFileWriterOptions options;
    options.chunk_rows = 32;
    options.index_stride = 256;
    options.compression = z;
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles), options);
    std::uint64_t frames = 0;
    append(writer, 0, 50000, frames);
    writer.flush();
    const Counts first{50000, frames};
    check_snapshot(path, "flushed", first);
    append(writer, 50000, 300000, frames);
    check_snapshot(path, "between", first);
    writer.flush();
    const Counts second{350000, frames};
    append(writer, 350000, 21, frames); // a partial chunk past the flush
    check_snapshot(path, "partial", second);
    writer.flush();
    check_snapshot(path, "flushed_again", {350021, frames});
}

TEST_CASE("Run file create over an existing file replaces it whole", "[unit]") {
    const auto dir = test::fresh_temp_dir("crash_replace");
    const auto path = dir / "run.h5";
    {
        auto old = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles));
        std::uint64_t frames = 0;
        append(old, 0, 30000, frames);
        old.close();
    }
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles));
    check_snapshot(path, "replaced", {});
}

TEST_CASE("Run file moved during the run is still written whole", "[unit]") {
    // The writer empties HDF5's metadata cache by reopening the file by name (after a flush, past
    // 1 MiB of metadata); a file moved away meanwhile is not reopened, just written on.
    const auto dir = test::fresh_temp_dir("crash_moved");
    const auto path = dir / "run.h5";
    RunFileWriterOptions options;
    options.chunk_rows = 32;
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles), options);
    std::uint64_t frames = 0;
    append(writer, 0, 1000, frames);
    writer.flush();
    const auto moved = dir / "moved.h5";
    std::filesystem::rename(path, moved);
    append(writer, 1000, 200000, frames);
    writer.flush(); // several MiB of chunk index: would reopen `path`
    append(writer, 201000, 1000, frames);
    writer.close();
    CHECK_FALSE(std::filesystem::exists(path));
    const auto reader = RunFileReader::open(moved);
    CHECK(reader.complete());
    CHECK(reader.event_count() == 202000);
    CHECK(reader.frame_count() == frames);
}

TEST_CASE("Run file killed after a compressed partial chunk moved: exactly the last flush",
          "[unit]") {
    // A flush writes the partial last chunk of each column; a later write completes it and, the
    // chunk compressed to another size, moves it and frees the old space, which the metadata on
    // disk (the last flush's) still points at. That space must not be reused before the next
    // flush (h5_file_creation). Uneven flushes, a snapshot before each.
    const auto name = GENERATE(from_range(compression_names()));
    const Compression c = *parse_compression(name);
    if (!compression_unavailable(c).empty()) {
        WARN("skipped, filter unavailable: " << compression_unavailable(c));
        return;
    }
    INFO("compression " << name);
    const auto dir = test::fresh_temp_dir("crash_moved_chunk_" + name);
    const auto path = dir / "run.h5";
    RunFileWriterOptions options;
    options.chunk_rows = 1000;
    options.index_stride = 250;
    options.compression = c;
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles), options);
    std::uint64_t frames = 0;
    std::uint64_t events = 0;
    Counts flushed{};
    for (int round = 0; round < 12; ++round) {
        const std::uint64_t n = 613 + 389 * static_cast<std::uint64_t>(round % 5);
        append(writer, events, n, frames);
        events += n;
        check_snapshot(path, "between_" + std::to_string(round), flushed);
        writer.flush();
        flushed = {events, frames};
    }
    check_snapshot(path, "last", flushed);
}

TEST_CASE("Run file killed at any step of a compressed flush or close: exactly the last flush",
          "[unit]") {
    // A compressed file keeps the rows after its last whole chunk in /events_tail, rewritten in
    // place by each flush. A snapshot at every step between two writes of every flush and of the
    // close (the file on disk then is what a kill leaves) must read exactly the previous flush's
    // rows. Flushes that complete no chunk, one chunk and several chunks since the last.
    const auto name = GENERATE(from_range(compression_names()));
    const Compression c = *parse_compression(name);
    if (c == Compression::none || !compression_unavailable(c).empty()) {
        return;
    }
    INFO("compression " << name);
    const auto dir = test::fresh_temp_dir("crash_steps_" + name);
    const auto path = dir / "run.h5";
    RunFileWriterOptions options;
    options.chunk_rows = 1000;
    options.index_stride = 250;
    options.compression = c;
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles), options);
    Counts flushed{};
    int snapshots = 0;
    std::vector<std::string> steps;
    writer.observe_flush_steps([&](const char* step) {
        steps.emplace_back(step);
        check_snapshot(path, "step_" + std::to_string(snapshots++), flushed, false);
    });
    std::uint64_t frames = 0;
    std::uint64_t events = 0;
    for (const std::uint64_t n : {10, 613, 377, 1002, 3500, 1, 2000, 999, 4100, 20000, 7}) {
        append(writer, events, n, frames);
        events += n;
        writer.flush();
        flushed = {events, frames};
        check_snapshot(path, "flushed_" + std::to_string(events), flushed);
    }
    append(writer, events, 555, frames); // rows after the last flush: lost by a kill
    writer.close();
    CHECK(std::count(steps.begin(), steps.end(), std::string("tail written")) == 11);
    CHECK(std::count(steps.begin(), steps.end(), std::string("chunks flushed")) == 7);
    CHECK(std::count(steps.begin(), steps.end(), std::string("tail removed")) == 1);
    const auto reader = RunFileReader::open(path);
    CHECK(reader.complete());
    REQUIRE(reader.event_count() == events + 555);
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    CHECK(H5Lexists(file, "/events_tail", H5P_DEFAULT) == 0); // the layout of every other file
    CHECK(rows_of(file, "/events/energy_rolling") == events + 555);
    H5Fclose(file);
    EventBatch got;
    reader.read_events(0, static_cast<std::size_t>(events + 555), event_columns::all, got);
    std::uint64_t bad = 0;
    for (std::uint64_t k = 0; k < events + 555; ++k) {
        bad += test::same_bits(got.events[k], test::synthetic_event(kSeed, k)) ? 0 : 1;
        bad += test::same_bits(got.ids[k], test::synthetic_ids(k, kParticles)) ? 0 : 1;
    }
    CHECK(bad == 0);
}

namespace {

/// Event i of a run that compresses like a real one: times on a grid, few distinct positions,
/// pairs, kinds and energies.
CollisionEvent compressible_event(std::uint64_t i) {
    CollisionEvent e{};
    e.time = 1e-6 * static_cast<double>(i / 3);
    for (int d = 0; d < 3; ++d) {
        e.position[d] = 0.001f * static_cast<float>((i * (d + 1)) % 97);
    }
    e.pair = static_cast<std::uint8_t>(i % 3);
    e.energy_normal = 1e-6f * static_cast<float>(i % 11);
    e.energy_tangential = 1e-7f * static_cast<float>(i % 5);
    e.energy_rolling = 0.0f;
    e.impact_speed = 0.01f * static_cast<float>(i % 13);
    e.kind = static_cast<EventKind>(i % 2);
    return e;
}

} // namespace

TEST_CASE("Run file written live with compression has no dead space but its event tail", "[unit]") {
    // The writer before the event tail rewrote each flush's partial chunk compressed, so every
    // flush left a moved chunk's old copy behind (file-space strategy NONE): 80 flushes here made
    // the live file 1.4 times its repack. Now the dead space is the removed tail alone:
    // one uncompressed chunk row (chunk_rows × 42 bytes without ids), whatever the flushes.
    const Compression c = Compression::lz4;
    if (!compression_unavailable(c).empty()) {
        WARN("skipped, filter unavailable: " << compression_unavailable(c));
        return;
    }
    const auto dir = test::fresh_temp_dir("crash_dead_space");
    const auto live = dir / "live.h5";
    RunFileWriterOptions options;
    options.chunk_rows = 4096;
    options.compression = c;
    constexpr std::uint64_t kEvents = 400000;
    constexpr std::uint64_t kFlushEvery = 5000;
    {
        auto writer = RunFileWriter::create(live, test::synthetic_meta(kSeed, kParticles), options);
        EventBatch b;
        for (std::uint64_t i = 0; i < kEvents; i += kFlushEvery) {
            b.events.clear();
            for (std::uint64_t k = i; k < i + kFlushEvery; ++k) {
                b.events.push_back(compressible_event(k));
            }
            writer.append_events(b);
            writer.flush();
        }
        writer.close();
    }
    const auto packed = dir / "packed.h5";
    const RepackResult r = repack_run_file(live, packed, c);
    REQUIRE(r.events == kEvents);
    const auto live_bytes = static_cast<double>(std::filesystem::file_size(live));
    const auto packed_bytes = static_cast<double>(std::filesystem::file_size(packed));
    const double tail_bytes = 42.0 * static_cast<double>(options.chunk_rows);
    INFO("live " << live_bytes << " B, repacked " << packed_bytes << " B, tail " << tail_bytes
                 << " B");
    CHECK(packed_bytes < 0.5 * 42.0 * kEvents); // the data compresses: the test can see moves
    CHECK(live_bytes <= packed_bytes + tail_bytes + 16384.0);
}
