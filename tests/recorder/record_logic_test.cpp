// StreamRecorder, the logic of drumbeat-record: a run streamed
// StreamSink -> StreamReceiver -> StreamRecorder -> FileSink gives the same file, dataset by
// dataset, as the same run through FileSink directly; bye totals are checked; a sender that dies
// leaves a valid file marked incomplete; another run's hello is ignored and counted; garbage is
// rejected while recording goes on; contents the file cannot take are refused.
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "stream_test_support.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cstring>

using namespace drumbeat;
using namespace std::chrono_literals;

namespace {

constexpr std::uint64_t kSeed = 4242;
constexpr std::uint32_t kParticles = 30;

test::Player player(const schema::RunMeta& meta, bool ids, const std::vector<std::size_t>& sizes) {
    return [meta, ids, sizes](recorder::EventSink& sink) {
        sink.begin_run(meta);
        std::uint64_t next = 0;
        std::uint64_t frame = 0;
        for (std::size_t b = 0; b < sizes.size(); ++b) {
            const auto batch = test::synthetic_batch(kSeed, next, sizes[b], ids, kParticles);
            next += sizes[b];
            sink.write_events(batch);
            if (b % 2 == 0) {
                const double t = batch.events.back().time;
                sink.write_frame(test::synthetic_frame(kSeed, frame, t, kParticles));
                sink.write_ledger(test::synthetic_ledger(kSeed, frame, t));
                ++frame;
            }
        }
        recorder::RunStatus status;
        status.end_time = test::synthetic_event(kSeed, next - 1).time;
        status.events = next;
        status.frames = frame;
        status.ledger_rows = frame;
        sink.end_run(status);
    };
}

template <class T>
bool same_vector_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// Every dataset of two run files compared: meta, each event column (stored total energy too),
/// ids, frames, ledger, completeness.
void check_same_file(const std::filesystem::path& a_path, const std::filesystem::path& b_path) {
    const auto a = schema::RunFileReader::open(a_path);
    const auto b = schema::RunFileReader::open(b_path);
    CHECK(schema::run_meta_to_json(a.meta()) == schema::run_meta_to_json(b.meta()));
    CHECK(a.complete() == b.complete());
    CHECK(a.end_time() == b.end_time());
    REQUIRE(a.event_count() == b.event_count());
    CHECK(a.has_ids() == b.has_ids());
    CHECK(a.index_stride() == b.index_stride());
    for (const schema::ColumnSet cols :
         {schema::event_columns::all, schema::event_columns::energy}) {
        schema::EventBatch ea;
        schema::EventBatch eb;
        a.read_events(0, a.event_count(), cols, ea);
        b.read_events(0, b.event_count(), cols, eb);
        CHECK(same_vector_bits(ea.events, eb.events));
        CHECK(same_vector_bits(ea.ids, eb.ids));
    }
    REQUIRE(a.frame_count() == b.frame_count());
    CHECK(a.frame_times() == b.frame_times());
    for (std::uint64_t k = 0; k < a.frame_count(); ++k) {
        const auto fa = a.read_frame(k);
        const auto fb = b.read_frame(k);
        CHECK(same_vector_bits(fa.position, fb.position));
        CHECK(same_vector_bits(fa.velocity, fb.velocity));
    }
    CHECK(same_vector_bits(a.ledger(), b.ledger()));
}

} // namespace

TEST_CASE("stream -> record -> file equals the file sink's file, dataset by dataset",
          "[integration]") {
    const bool ids = GENERATE(false, true);
    CAPTURE(ids);
    const auto dir = test::fresh_temp_dir("record-vs-file");
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    // Crosses the 65,536-row chunk and the 8,192-row index stride; odd engine batch sizes.
    const auto play = player(meta, ids, {1, 4095, 70000, 17, 3000, 9000});
    {
        recorder::FileSink direct(dir / "direct.h5");
        play(direct);
    }
    recorder::FileSink recorded(dir / "recorded.h5");
    const auto result = test::record_through_stream(play, recorded, dir);
    INFO(recorder::summary_line(result));
    CHECK(result.complete());
    CHECK(result.events == 1 + 4095 + 70000 + 17 + 3000 + 9000);
    CHECK(result.frames == 3);
    check_same_file(dir / "direct.h5", dir / "recorded.h5");
    // Independent check of the contents: the generator's events, bit for bit.
    const auto reader = schema::RunFileReader::open(dir / "recorded.h5");
    CHECK(reader.complete());
    schema::EventBatch got;
    reader.read_events(0, reader.event_count(), schema::event_columns::all, got);
    std::uint64_t bad = 0;
    for (std::uint64_t i = 0; i < got.size(); ++i) {
        bad += test::same_bits(got.events[i], test::synthetic_event(kSeed, i)) ? 0 : 1;
    }
    CHECK(bad == 0);
    std::filesystem::remove_all(dir);
}

TEST_CASE("bye totals that disagree with what arrived mark the run incomplete", "[integration]") {
    const auto dir = test::fresh_temp_dir("record-mismatch");
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    recorder::StreamReceiver rx({.endpoint = test::ipc_endpoint(dir, "rx.sock")});
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    test::RawSender tx(rx.endpoint());
    tx.send(enc.hello(meta));
    tx.send(enc.events(test::synthetic_batch(kSeed, 0, 10, false, 3)));
    schema::StreamTotals claimed;
    claimed.complete = true;
    claimed.events = 11; // one more than sent
    claimed.end_time = 1;
    tx.send(enc.bye(claimed));
    recorder::MemorySink sink;
    recorder::StreamRecorder rec(rx, sink, {.silence_timeout = 5s});
    const std::atomic<bool> stop{false};
    const auto r = rec.run(stop);
    CHECK(r.end == recorder::RecordEnd::incomplete);
    CHECK_THAT(r.message, Catch::Contains("11 events") && Catch::Contains("10 events"));
    REQUIRE(sink.status());
    CHECK_FALSE(sink.status()->complete);
    CHECK(sink.events().size() == 10);
    std::filesystem::remove_all(dir);
}

TEST_CASE("a sender that dies mid-run leaves a valid file marked incomplete", "[integration]") {
    const auto dir = test::fresh_temp_dir("record-died");
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    recorder::StreamReceiver rx({.endpoint = test::ipc_endpoint(dir, "rx.sock")});
    std::thread sender([&] {
        // The sink is destroyed without end_run: no bye, exactly like a killed simulator.
        recorder::StreamSink sink(rx.endpoint(), {.batch_events = 1000});
        sink.begin_run(meta);
        sink.write_events(test::synthetic_batch(kSeed, 0, 2500, true, kParticles));
        sink.write_frame(test::synthetic_frame(kSeed, 0, 0.001, kParticles));
    });
    recorder::FileSink file(dir / "died.h5");
    recorder::StreamRecorder rec(rx, file, {.silence_timeout = 400ms});
    const std::atomic<bool> stop{false};
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = rec.run(stop);
    sender.join();
    CHECK(std::chrono::steady_clock::now() - t0 < 10s);
    CHECK(r.end == recorder::RecordEnd::silence);
    CHECK_FALSE(r.bye);
    CHECK(r.events == 2500);
    const auto reader = schema::RunFileReader::open(dir / "died.h5");
    CHECK_FALSE(reader.complete());
    CHECK(reader.event_count() == 2500);
    CHECK(reader.frame_count() == 1);
    std::filesystem::remove_all(dir);
}

TEST_CASE("the stop flag closes the run incomplete, no hello means nothing recorded",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("record-stop");
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    recorder::StreamReceiver rx({.endpoint = test::ipc_endpoint(dir, "rx.sock")});
    {
        recorder::MemorySink sink;
        const std::atomic<bool> stop{true};
        const auto r = recorder::StreamRecorder(rx, sink).run(stop);
        CHECK(r.end == recorder::RecordEnd::no_hello);
        CHECK_FALSE(sink.status());
    }
    {
        recorder::MemorySink sink;
        const std::atomic<bool> stop{false};
        const auto r = recorder::StreamRecorder(rx, sink, {.hello_timeout = 100ms}).run(stop);
        CHECK(r.end == recorder::RecordEnd::no_hello);
    }
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    test::RawSender tx(rx.endpoint());
    tx.send(enc.hello(meta));
    tx.send(enc.events(test::synthetic_batch(kSeed, 0, 10, false, 3)));
    std::atomic<bool> stop{false};
    recorder::MemorySink sink;
    std::thread raiser([&] {
        std::this_thread::sleep_for(300ms);
        stop.store(true);
    });
    const auto r = recorder::StreamRecorder(rx, sink, {.silence_timeout = 30s}).run(stop);
    raiser.join();
    CHECK(r.end == recorder::RecordEnd::stopped);
    REQUIRE(sink.status());
    CHECK_FALSE(sink.status()->complete);
    CHECK(sink.events().size() == 10);
    std::filesystem::remove_all(dir);
}

TEST_CASE("another run's hello and messages are ignored and counted, garbage is rejected while "
          "recording goes on",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("record-other");
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    const schema::RunMeta other = test::stream_meta(kSeed + 1, 3);
    REQUIRE(meta.run_id != other.run_id);
    recorder::StreamReceiver rx(
        {.endpoint = test::ipc_endpoint(dir, "rx.sock"), .log_rejections = false});
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    schema::WireEncoder enc2(schema::RunId::from_hex(other.run_id));
    test::RawSender tx(rx.endpoint()); // one connection: arrival order = send order
    tx.send(enc.hello(meta));
    tx.send(enc.events(test::synthetic_batch(kSeed, 0, 10, false, 3)));
    tx.send(enc2.hello(other));
    tx.send(enc2.events(test::synthetic_batch(kSeed + 1, 0, 7, false, 3)));
    tx.send(enc2.events(test::synthetic_batch(kSeed + 1, 7, 7, false, 3)));
    tx.send_text({"events", std::string(64, 'z'), "junk"});
    tx.send_text({"nonsense"});
    tx.send(enc.hello(meta)); // the same run again: a no-op
    tx.send(enc.events(test::synthetic_batch(kSeed, 10, 10, false, 3)));
    schema::StreamTotals totals;
    totals.complete = true;
    totals.events = 20;
    totals.end_time = 2;
    tx.send(enc.bye(totals));
    recorder::MemorySink sink;
    const std::atomic<bool> stop{false};
    const auto r = recorder::StreamRecorder(rx, sink, {.silence_timeout = 5s}).run(stop);
    INFO(recorder::summary_line(r));
    CHECK(r.end == recorder::RecordEnd::complete);
    CHECK(r.events == 20);
    CHECK(r.other_runs == 1);
    CHECK(r.other_run_messages == 3);
    CHECK(r.rejected == 2);
    CHECK(r.gaps == 0);
    REQUIRE(sink.status());
    CHECK(sink.status()->complete);
    REQUIRE(sink.events().size() == 20);
    for (std::uint64_t i = 0; i < 20; ++i) {
        CHECK(test::same_bits(sink.events().events[i], test::synthetic_event(kSeed, i)));
    }
    CHECK(sink.meta().run_id == meta.run_id);
    std::filesystem::remove_all(dir);
}

TEST_CASE("well-formed messages the file cannot take are refused, and the run is incomplete",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("record-refused");
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    recorder::StreamReceiver rx({.endpoint = test::ipc_endpoint(dir, "rx.sock")});
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    test::RawSender tx(rx.endpoint());
    tx.send(enc.hello(meta));
    tx.send(enc.frame(test::synthetic_frame(kSeed, 0, 0.0, 2))); // 2 particles; the run has 3
    auto bad_pair = test::synthetic_batch(kSeed, 0, 4, false, 3);
    bad_pair.events[2].pair = 200; // the pair table has 5 entries
    tx.send(enc.events(bad_pair));
    tx.send(enc.events(test::synthetic_batch(kSeed, 4, 4, false, 3)));
    schema::StreamTotals totals;
    totals.complete = true;
    totals.events = 8;
    totals.frames = 1;
    tx.send(enc.bye(totals));
    recorder::MemorySink sink;
    const std::atomic<bool> stop{false};
    const auto r = recorder::StreamRecorder(rx, sink, {.silence_timeout = 5s}).run(stop);
    CHECK(r.end == recorder::RecordEnd::incomplete);
    CHECK(r.refused == 2);
    CHECK(r.events == 4);
    CHECK(r.frames == 0);
    CHECK_THAT(r.message, Catch::Contains("not written"));
    std::filesystem::remove_all(dir);
}
