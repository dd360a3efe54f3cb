// StreamRecorder on a stream whose messages arrive twice or out of order (a proxy that
// repeats, a sender that resends): a message is written once, a late one is written where it
// still fits and no longer counts as missed, and the bye judges the run by what was written.
#include "drumbeat/recorder/memory_sink.hpp"
#include "stream_test_support.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>

using namespace drumbeat;
using namespace std::chrono_literals;

namespace {

/// The bye of a run that its sender ends complete: `events` events and `frames` frames sent, the
/// last time 2 s.
template <class Encoder>
auto complete_bye(Encoder& enc, std::uint64_t events, std::uint64_t frames) {
    schema::StreamTotals totals;
    totals.complete = true;
    totals.events = events;
    totals.frames = frames;
    totals.end_time = 2;
    return enc.bye(totals);
}

constexpr std::uint64_t kSeed = 777;

recorder::RecordResult record(const std::function<void(test::RawSender&)>& send,
                              recorder::MemorySink& sink, const std::string& name) {
    const auto dir = test::fresh_temp_dir(name);
    recorder::StreamReceiver rx({.endpoint = test::ipc_endpoint(dir, "rx.sock")});
    {
        test::RawSender tx(rx.endpoint()); // one connection: arrival order = send order
        send(tx);
        const std::atomic<bool> stop{false};
        auto r =
            recorder::StreamRecorder(rx, sink, {.silence_timeout = 5s, .log_name = ""}).run(stop);
        std::filesystem::remove_all(dir);
        return r;
    }
}

} // namespace

TEST_CASE("A duplicated message is written once and the run stays complete", "[integration]") {
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    recorder::MemorySink sink;
    const auto r = record(
        [&](test::RawSender& tx) {
            tx.send(enc.hello(meta));
            const auto first = enc.events(test::synthetic_batch(kSeed, 0, 1, false, 3));
            tx.send(first);
            tx.send(first); // one event at one time: the time-order check lets it through
            const auto frame = enc.frame(test::synthetic_frame(kSeed, 0, 0.5, 3));
            tx.send(frame);
            tx.send(frame); // a frame at the same time as the last: the same
            tx.send(enc.events(test::synthetic_batch(kSeed, 1, 9, false, 3)));
            tx.send(complete_bye(enc, 10, 1));
        },
        sink, "record-dup");
    INFO(recorder::summary_line(r));
    CHECK(r.end == recorder::RecordEnd::complete);
    CHECK(r.duplicates == 2);
    CHECK(r.events == 10);
    CHECK(r.frames == 1);
    REQUIRE(sink.events().size() == 10);
    for (std::uint64_t i = 0; i < 10; ++i) {
        CHECK(test::same_bits(sink.events().events[i], test::synthetic_event(kSeed, i)));
    }
    CHECK_THAT(recorder::summary_line(r), Catch::Contains("duplicates dropped 2"));
}

TEST_CASE("A late message is no longer missed, and written where it still fits", "[integration]") {
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    recorder::MemorySink sink;
    const auto r = record(
        [&](test::RawSender& tx) {
            tx.send(enc.hello(meta));
            const auto a = enc.events(test::synthetic_batch(kSeed, 0, 5, false, 3));
            const auto f = enc.frame(test::synthetic_frame(kSeed, 0, 0.5, 3));
            const auto b = enc.events(test::synthetic_batch(kSeed, 5, 5, false, 3));
            tx.send(a);
            tx.send(b); // f is missing here: a gap of one
            tx.send(f); // ... and comes now: frames have their own time order
            tx.send(complete_bye(enc, 10, 1));
        },
        sink, "record-late");
    INFO(recorder::summary_line(r));
    CHECK(r.end == recorder::RecordEnd::complete);
    CHECK(r.gaps == 1);
    CHECK(r.missed == 0);
    CHECK(r.late == 1);
    CHECK(r.duplicates == 0);
    CHECK(r.events == 10);
    CHECK(r.frames == 1);
}

TEST_CASE("A late message that no longer fits is refused and the run is incomplete",
          "[integration]") {
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    recorder::MemorySink sink;
    const auto r = record(
        [&](test::RawSender& tx) {
            tx.send(enc.hello(meta));
            const auto a = enc.events(test::synthetic_batch(kSeed, 0, 5, false, 3));
            const auto b = enc.events(test::synthetic_batch(kSeed, 5, 5, false, 3));
            tx.send(b); // a is missing here ...
            tx.send(a); // ... and its events are earlier than b's: not written
            tx.send(a); // and once more: a duplicate now
            tx.send(complete_bye(enc, 10, 0));
        },
        sink, "record-late-refused");
    INFO(recorder::summary_line(r));
    CHECK(r.end == recorder::RecordEnd::incomplete);
    CHECK(r.late == 1);
    CHECK(r.duplicates == 1);
    CHECK(r.refused == 1);
    CHECK(r.events == 5);
    CHECK(sink.events().size() == 5);
}
