// FileSink: creation errors, synchronous validation, flush semantics, backpressure, the flush
// interval, completion flags and the XDMF sidecar. Crash and signal behaviour is tested with
// separate processes (tests/scripts/recorder_crash.cmake); disk-full in file_sink_error_test.cpp.
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "synthetic_run.hpp"
#include "test_paths.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

using namespace drumbeat;
using namespace std::chrono_literals;

namespace {
constexpr std::uint64_t kSeed = 7;
constexpr std::uint32_t kN = 8;

std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::size_t count_of(const std::string& text, const std::string& needle) {
    std::size_t n = 0;
    for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) {
        ++n;
    }
    return n;
}
} // namespace

TEST_CASE("FileSink: an unwritable path is an IoError at begin_run, naming the path", "[unit]") {
    const auto dir = test::fresh_temp_dir("file-sink-unwritable");
    const auto blocker = dir / "a-file";
    std::ofstream(blocker) << "x";
    for (const auto& bad : {dir / "missing-dir" / "run.h5", blocker / "run.h5"}) {
        CAPTURE(bad.string());
        recorder::FileSink sink(bad);
        try {
            sink.begin_run(test::synthetic_meta(kSeed, kN));
            FAIL("begin_run did not throw");
        } catch (const IoError& e) {
            CHECK_THAT(e.what(), Catch::Contains(bad.string()));
        }
        // Nothing started: the destructor has nothing to do, and no call is allowed but begin_run.
        CHECK_THROWS_AS(sink.write_events(test::synthetic_batch(kSeed, 0, 4, false, kN)),
                        InternalError);
    }
    std::filesystem::remove_all(dir);
}

TEST_CASE("FileSink: options are checked at construction", "[unit]") {
    recorder::FileSinkOptions zero_interval;
    zero_interval.flush_interval = 0ms;
    CHECK_THROWS_AS(recorder::FileSink("x.h5", zero_interval), ConfigError);
    recorder::FileSinkOptions zero_queue;
    zero_queue.queue_bytes = 0;
    CHECK_THROWS_AS(recorder::FileSink("x.h5", zero_queue), ConfigError);
    CHECK(recorder::FileSinkOptions{}.flush_interval <=
          1000ms); // the documented default bound (1 s)
}

TEST_CASE("FileSink: bad input is refused at the call, and the run goes on", "[unit]") {
    const auto dir = test::fresh_temp_dir("file-sink-refuse");
    const auto path = dir / "run.h5";
    {
        recorder::FileSink sink(path);
        sink.begin_run(test::synthetic_meta(kSeed, kN));
        sink.write_events(test::synthetic_batch(kSeed, 100, 10, true, kN));
        CHECK_THROWS_AS(sink.write_events(test::synthetic_batch(kSeed, 0, 10, true, kN)),
                        SchemaMismatch); // before the previous batch
        CHECK_THROWS_AS(sink.write_events(test::synthetic_batch(kSeed, 200, 10, false, kN)),
                        SchemaMismatch); // ids missing after batches with ids
        schema::Frame wrong = test::synthetic_frame(kSeed, 0, 1.0, kN + 1);
        CHECK_THROWS_AS(sink.write_frame(wrong), SchemaMismatch);
        sink.write_events(schema::EventBatch{}); // empty: ignored
        sink.write_events(test::synthetic_batch(kSeed, 110, 5, true, kN));
        sink.end_run({});
        CHECK_THROWS_AS(sink.flush(), InternalError); // nothing after end_run
    }
    const auto reader = schema::RunFileReader::open(path);
    CHECK(reader.complete());
    CHECK(reader.event_count() == 15);
    std::filesystem::remove_all(dir);
}

TEST_CASE("FileSink: flush() returns once everything queued is in the file", "[unit]") {
    const auto dir = test::fresh_temp_dir("file-sink-flush");
    std::mutex m;
    std::vector<recorder::FileSinkFlushInfo> flushes;
    recorder::FileSinkOptions options;
    options.on_flush = [&](const recorder::FileSinkFlushInfo& info) {
        std::lock_guard lock(m);
        flushes.push_back(info);
    };
    recorder::FileSink sink(dir / "run.h5", options);
    sink.begin_run(test::synthetic_meta(kSeed, kN));
    sink.write_events(test::synthetic_batch(kSeed, 0, 1000, false, kN));
    sink.write_frame(test::synthetic_frame(kSeed, 0, 0.0005, kN));
    sink.write_ledger(test::synthetic_ledger(kSeed, 0, 0.0005));
    sink.write_events(test::synthetic_batch(kSeed, 1000, 234, false, kN));
    sink.flush();
    {
        std::lock_guard lock(m);
        REQUIRE(!flushes.empty());
        CHECK(flushes.back().events == 1234);
        CHECK(flushes.back().frames == 1);
        CHECK(flushes.back().ledger_rows == 1);
        CHECK(flushes.back().last_event_time == test::synthetic_event(kSeed, 1233).time);
    }
    CHECK(sink.events_accepted() == 1234);
    sink.end_run({});
    std::filesystem::remove_all(dir);
}

TEST_CASE("FileSink: a tiny queue applies backpressure and loses nothing", "[integration]") {
    const auto dir = test::fresh_temp_dir("file-sink-backpressure");
    const auto path = dir / "run.h5";
    recorder::FileSinkOptions options;
    options.queue_bytes = 4096 * sizeof(schema::CollisionEvent); // one batch of 4,096
    constexpr std::size_t kBatch = 4096;
    constexpr std::size_t kBatches = 300; // 1.2 M events, 49 MiB of records
    recorder::FileSink sink(path, options);
    sink.begin_run(test::synthetic_meta(kSeed, kN));
    for (std::size_t b = 0; b < kBatches; ++b) {
        sink.write_events(test::synthetic_batch(kSeed, b * kBatch, kBatch, false, kN));
    }
    sink.end_run({});
    // The producer (generating + copying) is far faster than HDF5 here, so it must have waited.
    CHECK(sink.producer_wait_seconds() > 0);
    const auto reader = schema::RunFileReader::open(path);
    CHECK(reader.complete());
    REQUIRE(reader.event_count() == kBatch * kBatches);
    schema::EventBatch tail;
    reader.read_events(kBatch * kBatches - 3, 3, schema::event_columns::all, tail);
    for (std::size_t k = 0; k < 3; ++k) {
        CHECK(test::same_bits(tail.events[k],
                              test::synthetic_event(kSeed, kBatch * kBatches - 3 + k)));
    }
    std::filesystem::remove_all(dir);
}

TEST_CASE("FileSink: flushes at least every flush_interval while data arrives", "[integration]") {
    const auto dir = test::fresh_temp_dir("file-sink-interval");
    constexpr auto kInterval = 100ms;
    std::mutex m;
    std::vector<std::chrono::steady_clock::time_point> at;
    std::vector<std::uint64_t> rows; // /events rows made durable by each flush
    recorder::FileSinkOptions options;
    options.flush_interval = kInterval;
    options.on_flush = [&](const recorder::FileSinkFlushInfo& info) {
        std::lock_guard lock(m);
        at.push_back(std::chrono::steady_clock::now());
        rows.push_back(info.events);
    };
    recorder::FileSink sink(dir / "run.h5", options);
    sink.begin_run(test::synthetic_meta(kSeed, kN));
    const auto start = std::chrono::steady_clock::now();
    std::uint64_t next = 0;
    // The scheduling delay this thread sees (how much longer than asked its sleeps last): the
    // writer thread can be delayed as much on a loaded machine.
    double late = 0.0;
    while (std::chrono::steady_clock::now() - start < 800ms) { // ~100 batches over 0.8 s
        sink.write_events(test::synthetic_batch(kSeed, next, 500, false, kN));
        next += 500;
        const auto before = std::chrono::steady_clock::now();
        std::this_thread::sleep_for(8ms);
        late = std::max(
            late,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - before - 8ms).count());
    }
    const auto stop = std::chrono::steady_clock::now();
    // Idle with data: the last rows get flushed too, one interval after the last flush (or by
    // the flush the last batch itself was due for, which may come before `stop`). Wait for the
    // flush that holds every row on a condition (bounded at 3 s: a loaded machine can delay the
    // writer thread well past 2 intervals) rather than for a fixed time.
    std::vector<std::chrono::steady_clock::time_point> seen;
    std::vector<std::uint64_t> seen_rows;
    const auto idle_deadline = stop + 3s;
    while (true) {
        {
            std::lock_guard lock(m);
            seen = at;
            seen_rows = rows;
        }
        if ((!seen_rows.empty() && seen_rows.back() == next) ||
            std::chrono::steady_clock::now() > idle_deadline) {
            break;
        }
        std::this_thread::sleep_for(10ms);
    }
    sink.end_run({});
    // Tolerance: a flush is due interval after the previous one and happens at the next batch
    // (<= 8 ms + scheduling later); allow 60 ms, plus the longest scheduling delay the producer
    // saw (a loaded 2-core machine delays both threads alike). A sink that does not flush on
    // time misses by the whole 0.8 s.
    INFO("longest scheduling delay seen " << late << " s");
    REQUIRE(seen.size() >= 7);
    auto previous = start;
    for (const auto& t : seen) {
        if (t > stop) {
            break;
        }
        CHECK(std::chrono::duration<double>(t - previous).count() <= 0.160 + late);
        previous = t;
    }
    CHECK(seen_rows.back() == next); // every row flushed before end_run, while idle
    std::filesystem::remove_all(dir);
}

TEST_CASE("FileSink: end_run(incomplete) and a destructor without end_run keep every row and "
          "leave complete = 0",
          "[unit]") {
    const auto dir = test::fresh_temp_dir("file-sink-incomplete");
    const bool via_destructor = GENERATE(false, true);
    CAPTURE(via_destructor);
    const auto path = dir / "run.h5";
    {
        recorder::FileSink sink(path);
        sink.begin_run(test::synthetic_meta(kSeed, kN));
        sink.write_events(test::synthetic_batch(kSeed, 0, 777, true, kN));
        sink.write_frame(test::synthetic_frame(kSeed, 0, 0.0004, kN));
        sink.write_ledger(test::synthetic_ledger(kSeed, 0, 0.0004));
        if (!via_destructor) {
            recorder::RunStatus status;
            status.complete = false;
            status.reason = "stopped by SIGTERM";
            sink.end_run(status);
        }
    }
    const auto reader = schema::RunFileReader::open(path);
    CHECK_FALSE(reader.complete());
    CHECK(reader.event_count() == 777);
    CHECK(reader.frame_count() == 1);
    CHECK(reader.ledger().size() == 1);
    CHECK(std::filesystem::exists(dir / "run.xmf"));
    std::filesystem::remove_all(dir);
}

TEST_CASE("FileSink: the XDMF sidecar names every frame and the datasets", "[unit]") {
    const auto dir = test::fresh_temp_dir("file-sink-xdmf");
    recorder::FileSink sink(dir / "drum run.h5"); // a space in the name on purpose
    CHECK(sink.xdmf_path() == dir / "drum run.xmf");
    sink.begin_run(test::synthetic_meta(kSeed, kN));
    for (int k = 0; k < 3; ++k) {
        sink.write_frame(test::synthetic_frame(kSeed, k, 0.01 * k, kN));
        sink.write_ledger(test::synthetic_ledger(kSeed, k, 0.01 * k));
    }
    sink.end_run({});
    const std::string xml = read_text(dir / "drum run.xmf");
    CHECK(count_of(xml, "<Grid Name=\"frame_") == 3);
    CHECK(count_of(xml, "CollectionType=\"Temporal\"") == 1);
    CHECK(count_of(xml, "TopologyType=\"Polyvertex\" NumberOfElements=\"8\"") == 3);
    CHECK(count_of(xml, "<Time Value=\"0.02\"/>") == 1);
    CHECK(count_of(xml, "drum run.h5:/frames/position</DataItem>") == 3);
    CHECK(count_of(xml, "drum run.h5:/frames/velocity</DataItem>") == 3);
    CHECK(count_of(xml, "drum run.h5:/particles/species</DataItem>") == 3);
    CHECK(count_of(xml, "drum run.h5:/particles/radius</DataItem>") == 3);
    CHECK(count_of(xml, ">2 0 0 1 1 1 1 8 3</DataItem>") == 2); // frame 2's two hyperslabs
    CHECK(count_of(xml, "Dimensions=\"3 8 3\"") == 6);
    CHECK_FALSE(std::filesystem::exists(dir / "drum run.xmf.tmp"));
    std::filesystem::remove_all(dir);
}

// FileSink::begin_checkpoint: the arrays drained while events keep coming go to the writer
// thread in order; the commit has the counts of its moment; the file reads back the values put.
TEST_CASE("FileSink: a checkpoint written as it is made reads back whole", "[unit]") {
    const auto dir = test::fresh_temp_dir("file-sink-checkpoint");
    {
        recorder::FileSink sink(dir / "run.h5");
        sink.begin_run(test::synthetic_meta(kSeed, kN));
        sink.write_events(test::synthetic_batch(kSeed, 0, 100, false, kN));
        schema::Checkpoint cp;
        cp.time = 0.25;
        cp.step = 250;
        sink.begin_checkpoint(cp);
        REQUIRE(cp.writer);
        std::vector<double> x(3 * kN);
        for (std::size_t k = 0; k < x.size(); ++k) {
            x[k] = 0.125 * static_cast<double>(k) - 1.0;
        }
        cp.put<double>("x", x, 3);
        cp.drain();
        CHECK(cp.arrays.empty());
        sink.write_events(test::synthetic_batch(kSeed, 100, 20, false, kN));
        cp.put_value<std::uint64_t>("n", 42);
        cp.drain();
        cp.put<std::int32_t>("slot", std::vector<std::int32_t>{-1, 5});
        sink.write_checkpoint(std::move(cp));
        sink.end_run({});
    }
    const auto all = schema::read_checkpoints(dir / "run.h5");
    REQUIRE(all.size() == 1);
    CHECK(all[0].time == 0.25);
    CHECK(all[0].step == 250);
    CHECK(all[0].event_count == 120);
    const auto x = all[0].get<double>("x", 3);
    REQUIRE(x.size() == 3 * kN);
    for (std::size_t k = 0; k < x.size(); ++k) {
        CHECK(x[k] == 0.125 * static_cast<double>(k) - 1.0);
    }
    CHECK(all[0].get_value<std::uint64_t>("n") == 42);
    CHECK(all[0].get<std::int32_t>("slot") == std::vector<std::int32_t>{-1, 5});
    std::filesystem::remove_all(dir);
}
