// One round-trip body over every sink kind: the same seeded synthetic run is
// played into a sink, read back, and compared bit for bit (memcmp) with the events, frames and
// ledger rebuilt independently from the generator (synthetic_run.hpp).
//
// Kinds: memory, file (FileSink -> RunFileReader), stream (StreamSink -> ZeroMQ PUSH/PULL over ipc
// -> StreamRecorder, the logic of drumbeat-record -> FileSink -> RunFileReader). To add a kind, add
// its name to the GENERATE list below and a branch to record_with().
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "stream_test_support.hpp"
#include "synthetic_run.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <functional>
#include <string>
#include <vector>

using namespace drumbeat;

namespace {

/// What a sink recorded, in a form every kind can produce.
struct RecordedRun {
    schema::RunMeta meta;
    schema::EventBatch events;
    std::vector<schema::Frame> frames;
    std::vector<schema::LedgerRecord> ledger;
    bool complete = false;
};

constexpr std::uint64_t kSeed = 20240607;
constexpr std::uint32_t kParticles = 50;
/// Uneven batches crossing the default 65,536-row chunk and the 8,192-row index stride.
const std::vector<std::size_t> kBatches = {1, 4095, 70000, 17, 65536, 3000, 8192};

using Player = std::function<void(recorder::EventSink&)>;

/// Plays the synthetic run: batches, a frame + ledger row after every other batch, one explicit
/// flush in the middle, end_run(complete).
Player synthetic_player(const schema::RunMeta& meta, bool ids) {
    return [meta, ids](recorder::EventSink& sink) {
        sink.begin_run(meta);
        std::uint64_t next = 0;
        std::uint64_t frame = 0;
        for (std::size_t b = 0; b < kBatches.size(); ++b) {
            const schema::EventBatch batch =
                test::synthetic_batch(kSeed, next, kBatches[b], ids, kParticles);
            next += kBatches[b];
            sink.write_events(batch);
            if (b % 2 == 1) {
                const double t = batch.events.back().time;
                sink.write_frame(test::synthetic_frame(kSeed, frame, t, kParticles));
                sink.write_ledger(test::synthetic_ledger(kSeed, frame, t));
                ++frame;
            }
            if (b == 3) {
                sink.flush();
            }
        }
        recorder::RunStatus status;
        status.events = next;
        status.frames = frame;
        status.ledger_rows = frame;
        sink.end_run(status);
    };
}

RecordedRun read_file(const std::filesystem::path& path) {
    const auto reader = schema::RunFileReader::open(path);
    RecordedRun run;
    run.meta = reader.meta();
    run.complete = reader.complete();
    reader.read_events(0, reader.event_count(), schema::event_columns::all, run.events);
    for (std::uint64_t k = 0; k < reader.frame_count(); ++k) {
        run.frames.push_back(reader.read_frame(k));
    }
    run.ledger = reader.ledger();
    return run;
}

/// Plays the run into a sink of `kind` and returns what it recorded.
RecordedRun record_with(const std::string& kind, const Player& play) {
    if (kind == "memory") {
        recorder::MemorySink sink;
        play(sink);
        RecordedRun run;
        run.meta = sink.meta();
        run.events = sink.events();
        run.frames = sink.frames();
        run.ledger = sink.ledger();
        run.complete = sink.status() && sink.status()->complete;
        return run;
    }
    if (kind == "file") {
        const auto dir = test::fresh_temp_dir("sink-roundtrip-file");
        const auto path = dir / "run.h5";
        {
            recorder::FileSink sink(path);
            play(sink);
        }
        RecordedRun run = read_file(path);
        std::filesystem::remove_all(dir);
        return run;
    }
    if (kind == "stream") {
        const auto dir = test::fresh_temp_dir("sink-roundtrip-stream");
        const auto path = dir / "run.h5";
        {
            recorder::FileSink sink(path);
            const auto result = test::record_through_stream(play, sink, dir);
            CHECK(result.complete());
        }
        RecordedRun run = read_file(path);
        std::filesystem::remove_all(dir);
        return run;
    }
    FAIL("unknown sink kind " << kind);
    return {};
}

} // namespace

TEST_CASE("every sink records the same seeded run bit for bit", "[integration]") {
    const std::string kind = GENERATE(as<std::string>{}, "memory", "file", "stream");
    const bool ids = GENERATE(true, false);
    CAPTURE(kind, ids);
    // stream_meta: the synthetic meta with what the wire codec requires (version, 32-hex run id).
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    const RecordedRun got = record_with(kind, synthetic_player(meta, ids));

    CHECK(got.complete);
    CHECK(got.meta.run_id == meta.run_id);
    CHECK(got.meta.seed == meta.seed);
    CHECK(got.meta.particles.species == meta.particles.species);
    CHECK(got.meta.particles.radius == meta.particles.radius);

    // Events: rebuilt from the generator, compared record by record with memcmp.
    std::uint64_t total = 0;
    for (const std::size_t n : kBatches) {
        total += n;
    }
    REQUIRE(got.events.size() == total);
    REQUIRE(got.events.ids.size() == (ids ? total : 0));
    std::uint64_t bad_events = 0;
    std::uint64_t bad_ids = 0;
    for (std::uint64_t i = 0; i < total; ++i) {
        bad_events +=
            test::same_bits(got.events.events[i], test::synthetic_event(kSeed, i)) ? 0 : 1;
        if (ids) {
            bad_ids +=
                test::same_bits(got.events.ids[i], test::synthetic_ids(i, kParticles)) ? 0 : 1;
        }
    }
    CHECK(bad_events == 0);
    CHECK(bad_ids == 0);

    // Frames and ledger rows: frame k follows batch 2k + 1 at that batch's last event time.
    std::vector<double> frame_times;
    std::uint64_t end = 0;
    for (std::size_t b = 0; b < kBatches.size(); ++b) {
        end += kBatches[b];
        if (b % 2 == 1) {
            frame_times.push_back(test::synthetic_event(kSeed, end - 1).time);
        }
    }
    REQUIRE(got.frames.size() == frame_times.size());
    REQUIRE(got.ledger.size() == frame_times.size());
    for (std::size_t k = 0; k < frame_times.size(); ++k) {
        const schema::Frame want = test::synthetic_frame(kSeed, k, frame_times[k], kParticles);
        CHECK(test::same_bits(got.frames[k].time, want.time));
        REQUIRE(got.frames[k].position.size() == want.position.size());
        REQUIRE(got.frames[k].velocity.size() == want.velocity.size());
        CHECK(std::memcmp(got.frames[k].position.data(), want.position.data(),
                          want.position.size() * sizeof(float)) == 0);
        CHECK(std::memcmp(got.frames[k].velocity.data(), want.velocity.data(),
                          want.velocity.size() * sizeof(float)) == 0);
        CHECK(test::same_bits(got.ledger[k], test::synthetic_ledger(kSeed, k, frame_times[k])));
    }
}
