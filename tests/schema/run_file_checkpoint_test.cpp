// Checkpoints in the run file (docs/HDF5_LAYOUT.md "Checkpoints"): the arrays read back as
// written, the file keeps the latest two, and RunFileWriter::resume cuts the file back to a
// checkpoint's counts so that appending the same rows again gives the file written straight
// through (the reference: a second writer that was never interrupted).
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cstring>
#include <vector>

using namespace drumbeat::schema;

namespace {

RunMeta meta() {
    return drumbeat::test::RunMetaBuilder()
        .run_id("checkpoint")
        .species({{"media", "media", "steel", 0.01, 7800.0}})
        .particles({0, 0}, {0.005f, 0.005f})
        .build();
}

RunFileWriterOptions small_chunks() {
    RunFileWriterOptions o;
    o.chunk_rows = 16; // partial chunks at every checkpoint
    o.index_stride = 8;
    o.compression = Compression::none;
    return o;
}

EventBatch events(std::size_t first, std::size_t count) {
    EventBatch b;
    for (std::size_t k = first; k < first + count; ++k) {
        CollisionEvent e{};
        e.time = 1e-3 * static_cast<double>(k);
        e.energy_normal = static_cast<float>(k);
        e.kind = EventKind::closed;
        b.events.push_back(e);
    }
    return b;
}

Frame frame(double t) {
    Frame f;
    f.time = t;
    f.position = {static_cast<float>(t), 0, 0, 0, static_cast<float>(t), 0};
    f.velocity = {1, 2, 3, 4, 5, 6};
    return f;
}

LedgerRecord row(double t) {
    LedgerRecord r{};
    r.time = t;
    r.kinetic = 2 * t;
    return r;
}

Checkpoint state(double t) {
    Checkpoint cp;
    cp.time = t;
    cp.step = static_cast<std::uint64_t>(1000 * t);
    const std::vector<double> x{t, 1.5, -2.25, 3e-300, 4, 5};
    cp.put<double>("x", x, 3);
    cp.put_value<std::uint64_t>("n", 12345678901234ULL);
    cp.put<std::int32_t>("slot", std::vector<std::int32_t>{-1, 7, -1});
    cp.put<std::uint8_t>("empty", std::vector<std::uint8_t>{});
    return cp;
}

/// Rows [0, 3) then the first half (events 0..40, frames 0..2) up to the checkpoint at t = 0.04.
void first_half(RunFileWriter& w) {
    w.append_events(events(0, 41));
    for (int k = 0; k < 3; ++k) {
        w.append_frame(frame(0.02 * k));
        w.append_ledger(row(0.02 * k));
    }
}

void second_half(RunFileWriter& w) {
    w.append_events(events(41, 30));
    w.append_frame(frame(0.06));
    w.append_ledger(row(0.06));
}

} // namespace

TEST_CASE("Checkpoints: arrays read back, the latest two are kept", "[unit]") {
    const auto dir = drumbeat::test::fresh_temp_dir("checkpoint-slots");
    const auto path = dir / "run.h5";
    {
        auto w = RunFileWriter::create(path, meta(), small_chunks());
        CHECK(read_checkpoints(path).empty());
        for (int k = 1; k <= 3; ++k) {
            w.append_events(events(static_cast<std::size_t>(10 * (k - 1)), 10));
            Checkpoint cp = state(0.01 * k);
            w.write_checkpoint(cp);
            CHECK(cp.sequence == static_cast<std::uint64_t>(k));
            CHECK(cp.event_count == static_cast<std::uint64_t>(10 * k));
        }
        w.close();
    }
    const auto all = read_checkpoints(path);
    REQUIRE(all.size() == 2);
    CHECK(all[0].sequence == 2);
    CHECK(all[1].sequence == 3);
    CHECK(all[1].time == 0.03);
    CHECK(all[1].event_count == 30);
    CHECK(all[0].event_count == 20);
    const auto x = all[1].get<double>("x", 3);
    CHECK(x == std::vector<double>{0.03, 1.5, -2.25, 3e-300, 4, 5});
    CHECK(all[1].get_value<std::uint64_t>("n") == 12345678901234ULL);
    CHECK(all[1].get<std::int32_t>("slot") == std::vector<std::int32_t>{-1, 7, -1});
    CHECK(all[1].get<std::uint8_t>("empty").empty());
    CHECK_THROWS_AS(all[1].get<double>("x", 2), drumbeat::SchemaMismatch);
    CHECK_THROWS_AS(all[1].get<double>("missing"), drumbeat::SchemaMismatch);
    CHECK(read_checkpoints(path, false).back().arrays.empty());
}

TEST_CASE("Checkpoints: those marked keep stay after the slots moved on", "[unit]") {
    // Five checkpoints, 2 and 4 marked keep: the file holds 4 and 5 in the slots and 2 and 4 under
    // /checkpoint/kept; read back once each, oldest first, with their own arrays.
    const auto dir = drumbeat::test::fresh_temp_dir("checkpoint-kept");
    const auto path = dir / "run.h5";
    {
        auto w = RunFileWriter::create(path, meta(), small_chunks());
        for (int k = 1; k <= 5; ++k) {
            w.append_events(events(static_cast<std::size_t>(10 * (k - 1)), 10));
            Checkpoint cp = state(0.01 * k);
            cp.keep = k % 2 == 0;
            w.write_checkpoint(cp);
        }
        w.close();
    }
    const auto all = read_checkpoints(path);
    REQUIRE(all.size() == 3);
    CHECK(all[0].sequence == 2);
    CHECK(all[1].sequence == 4);
    CHECK(all[2].sequence == 5);
    CHECK(all[0].time == 0.02);
    CHECK(all[0].event_count == 20);
    CHECK(all[0].get<double>("x", 3) == std::vector<double>{0.02, 1.5, -2.25, 3e-300, 4, 5});
    CHECK(all[1].get<double>("x", 3)[0] == 0.04);
    CHECK(all[2].get<double>("x", 3)[0] == 0.05);
    // One of them alone, from a slot and from /checkpoint/kept: the clock and arrays it was
    // written with (state()), the others' arrays unread; with names, only those arrays.
    const Checkpoint kept = read_checkpoint(path, 2);
    CHECK(kept.sequence == 2);
    CHECK(kept.time == 0.02);
    CHECK(kept.event_count == 20);
    CHECK(kept.arrays.size() == 4);
    CHECK(kept.get<double>("x", 3) == std::vector<double>{0.02, 1.5, -2.25, 3e-300, 4, 5});
    CHECK(kept.get<std::int32_t>("slot") == std::vector<std::int32_t>{-1, 7, -1});
    const Checkpoint last = read_checkpoint(path, 5);
    CHECK(last.time == 0.05);
    CHECK(last.get_value<std::uint64_t>("n") == 12345678901234ULL);
    const Checkpoint some = read_checkpoint(path, 4, {"n", "missing"});
    REQUIRE(some.arrays.size() == 1);
    CHECK(some.get_value<std::uint64_t>("n") == 12345678901234ULL);
    CHECK_FALSE(some.has("x"));
    // 3 was overwritten (a slot, not kept), 6 never written, 0 is no sequence.
    CHECK_THROWS_AS(read_checkpoint(path, 3), drumbeat::SchemaMismatch);
    CHECK_THROWS_AS(read_checkpoint(path, 6), drumbeat::SchemaMismatch);
    CHECK_THROWS_AS(read_checkpoint(path, 0), drumbeat::SchemaMismatch);
    // Without keep, only the latest two (as above).
    const auto path2 = dir / "run2.h5";
    {
        auto w = RunFileWriter::create(path2, meta(), small_chunks());
        for (int k = 1; k <= 5; ++k) {
            Checkpoint cp = state(0.01 * k);
            w.write_checkpoint(cp);
        }
        w.close();
    }
    CHECK(read_checkpoints(path2).size() == 2);
}

TEST_CASE("Checkpoints: resume cuts the file back and appends as if never stopped", "[unit]") {
    // Compressed too: the killed file holds rows 80-90 in its event tail (whole chunks to 80),
    // and the checkpoint counts 41, so the resume reads rows 32-40 back from a whole chunk and
    // cuts the columns to 32 (docs/HDF5_LAYOUT.md "Compressed files written live").
    const std::string name = GENERATE(as<std::string>(), "none", "lz4");
    const Compression z = *parse_compression(name);
    if (!compression_unavailable(z).empty()) {
        return;
    }
    INFO("compression " << name);
    RunFileWriterOptions options = small_chunks();
    options.compression = z;
    RunMeta m = meta();
    m.scene_json = R"({"output": {"compression": ")" + name + R"("}})";
    const auto dir = drumbeat::test::fresh_temp_dir("checkpoint-resume-" + name);
    const auto straight = dir / "straight.h5";
    const auto resumed = dir / "resumed.h5";
    {
        auto w = RunFileWriter::create(straight, m, options);
        first_half(w);
        second_half(w);
        w.close();
    }
    {
        auto w = RunFileWriter::create(resumed, m, options);
        first_half(w);
        Checkpoint cp = state(0.04);
        w.write_checkpoint(cp);
        // Written after the checkpoint, then lost to a "kill": other values, more rows.
        w.append_events(events(100, 50));
        w.append_frame(frame(0.5));
        w.append_ledger(row(0.5));
        w.set_stop_reason("killed");
        w.flush();
    } // destroyed without close: complete = 0
    const auto cps = read_checkpoints(resumed);
    REQUIRE(cps.size() == 1);
    CHECK(cps[0].event_count == 41);
    CHECK(cps[0].frame_count == 3);
    CHECK(cps[0].ledger_count == 3);
    {
        CHECK(RunFileReader::open(resumed).event_count() == 91); // the "killed" file
        auto w = RunFileWriter::resume(resumed, cps[0], options);
        CHECK(w.event_count() == 41);
        CHECK(w.frame_count() == 3);
        CHECK(w.ledger_count() == 3);
        CHECK_FALSE(RunFileReader::open(resumed).complete());
        second_half(w);
        w.close();
    }
    const auto a = RunFileReader::open(straight);
    const auto b = RunFileReader::open(resumed);
    CHECK(b.complete());
    REQUIRE(b.event_count() == a.event_count());
    EventBatch ea;
    EventBatch eb;
    a.read_events(0, a.event_count(), event_columns::all, ea);
    b.read_events(0, b.event_count(), event_columns::all, eb);
    CHECK(std::memcmp(ea.events.data(), eb.events.data(),
                      ea.events.size() * sizeof(CollisionEvent)) == 0);
    CHECK(b.frame_times() == a.frame_times());
    CHECK(b.first_row_at_or_after(0.05) == a.first_row_at_or_after(0.05));
    CHECK(b.end_time() == a.end_time());
}

// RunFileWriter::begin_checkpoint: the arrays go into the slot as Checkpoint::drain() hands
// them over, write_checkpoint commits; one begun and never committed stays invalid (the one
// before it is the latest), and a whole write after it takes its place.
TEST_CASE("Checkpoints: written as they are made, valid once committed", "[unit]") {
    const auto dir = drumbeat::test::fresh_temp_dir("checkpoint-stream");
    const auto path = dir / "run.h5";
    {
        auto w = RunFileWriter::create(path, meta(), small_chunks());
        Checkpoint first = state(0.01);
        w.write_checkpoint(first);
        w.append_events(events(0, 20));
        Checkpoint cp;
        cp.time = 0.02;
        cp.step = 20;
        w.begin_checkpoint(cp);
        CHECK(cp.sequence == 2);
        cp.put<double>("x", std::vector<double>{0.02, 1, 2}, 3);
        cp.put_value<std::uint64_t>("n", 7);
        cp.drain();
        CHECK(cp.arrays.empty());
        CHECK(cp.drained_arrays == 2);
        CHECK(cp.drained_bytes == 32);
        w.append_events(events(20, 5)); // (the counts are those of the commit)
        cp.put<std::int32_t>("slot", std::vector<std::int32_t>{3, -1});
        w.write_checkpoint(cp);
        CHECK(cp.event_count == 25);
        // begun, then dropped for a whole one
        Checkpoint dropped;
        w.begin_checkpoint(dropped);
        dropped.put_value<std::uint64_t>("n", 99);
        dropped.drain();
        Checkpoint third = state(0.03);
        w.write_checkpoint(third);
        CHECK(third.sequence == 3);
        // begun, never committed
        Checkpoint open;
        w.begin_checkpoint(open);
        CHECK(open.sequence == 4);
        open.put_value<std::uint64_t>("n", 98);
        open.drain();
        w.close();
    }
    const auto all = read_checkpoints(path);
    REQUIRE(all.size() == 1); // slot_0 held 2 and was being rewritten as 4
    CHECK(all[0].sequence == 3);
    CHECK(all[0].time == 0.03);
    CHECK(all[0].get_value<std::uint64_t>("n") == 12345678901234ULL);
    // the committed streamed one, from a file where nothing followed it
    const auto path2 = dir / "run2.h5";
    {
        auto w = RunFileWriter::create(path2, meta(), small_chunks());
        Checkpoint cp;
        cp.time = 0.5;
        cp.step = 500;
        w.begin_checkpoint(cp);
        cp.put<double>("x", std::vector<double>{0.5, -1, 3e-300}, 3);
        cp.drain();
        cp.put<std::uint8_t>("empty", std::vector<std::uint8_t>{});
        w.write_checkpoint(cp);
        w.close();
    }
    const auto one = read_checkpoints(path2);
    REQUIRE(one.size() == 1);
    CHECK(one[0].sequence == 1);
    CHECK(one[0].step == 500);
    CHECK(one[0].get<double>("x", 3) == std::vector<double>{0.5, -1, 3e-300});
    CHECK(one[0].get<std::uint8_t>("empty").empty());
}
