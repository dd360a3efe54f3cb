// StreamSink -> StreamReceiver: endpoint specs, the round trip bit for
// bit over ipc and tcp loopback, re-batching, backpressure with a slow consumer (nothing lost),
// and PUB mode (repeated hello for late joiners). Expected values come from the synthetic
// generator (synthetic_run.hpp), never from the code under test.
#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "stream_test_support.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cstring>

using namespace drumbeat;
using namespace std::chrono_literals;

namespace {

constexpr std::uint64_t kSeed = 77;
constexpr std::uint32_t kParticles = 40;

/// What a receiver collected from one stream.
struct Collected {
    std::vector<schema::DecodedMessage> messages;
    schema::EventBatch events;
    std::vector<std::size_t> event_message_sizes;
    std::vector<schema::Frame> frames;
    std::vector<schema::LedgerRecord> ledger;
    std::optional<schema::StreamTotals> bye;
    std::size_t hellos = 0;
};

/// Receives until a bye or until nothing came for `quiet` (every loop bounded in time).
Collected collect(recorder::StreamReceiver& rx, std::chrono::milliseconds quiet = 5s,
                  std::chrono::milliseconds pause = 0ms) {
    Collected c;
    for (int guard = 0; guard < 1'000'000; ++guard) {
        auto m = rx.receive(quiet);
        if (!m) {
            break;
        }
        if (pause.count() > 0) {
            std::this_thread::sleep_for(pause);
        }
        if (std::holds_alternative<schema::HelloMessage>(m->body)) {
            ++c.hellos;
        } else if (auto* e = std::get_if<schema::EventsMessage>(&m->body)) {
            c.event_message_sizes.push_back(e->batch.size());
            c.events.events.insert(c.events.events.end(), e->batch.events.begin(),
                                   e->batch.events.end());
            c.events.ids.insert(c.events.ids.end(), e->batch.ids.begin(), e->batch.ids.end());
        } else if (auto* f = std::get_if<schema::FrameMessage>(&m->body)) {
            c.frames.push_back(f->frame);
        } else if (auto* l = std::get_if<schema::LedgerMessage>(&m->body)) {
            c.ledger.insert(c.ledger.end(), l->rows.begin(), l->rows.end());
        } else if (auto* b = std::get_if<schema::ByeMessage>(&m->body)) {
            c.bye = b->totals;
        }
        c.messages.push_back(std::move(*m));
        if (c.bye) {
            rx.close(); // the sender waits for this before disconnecting
            break;
        }
    }
    return c;
}

/// Plays `batches` (sizes) of synthetic events, a frame + ledger row after every other batch.
struct Plan {
    std::vector<std::size_t> batches;
    bool ids = false;
    std::uint64_t events() const {
        std::uint64_t n = 0;
        for (auto b : batches) {
            n += b;
        }
        return n;
    }
    std::vector<double> frame_times() const {
        std::vector<double> t;
        std::uint64_t end = 0;
        for (std::size_t b = 0; b < batches.size(); ++b) {
            end += batches[b];
            if (b % 2 == 1) {
                t.push_back(test::synthetic_event(kSeed, end - 1).time);
            }
        }
        return t;
    }
    void play(recorder::EventSink& sink, const schema::RunMeta& meta) const {
        sink.begin_run(meta);
        std::uint64_t next = 0;
        std::uint64_t frame = 0;
        for (std::size_t b = 0; b < batches.size(); ++b) {
            const auto batch = test::synthetic_batch(kSeed, next, batches[b], ids, kParticles);
            next += batches[b];
            sink.write_events(batch);
            if (b % 2 == 1) {
                const double t = batch.events.back().time;
                sink.write_frame(test::synthetic_frame(kSeed, frame, t, kParticles));
                sink.write_ledger(test::synthetic_ledger(kSeed, frame, t));
                ++frame;
            }
        }
        recorder::RunStatus status;
        status.end_time = 1.5;
        sink.end_run(status);
    }
};

/// Checks everything collected against the generator, bit for bit.
void check_against_plan(const Collected& c, const Plan& plan, const schema::RunMeta& meta) {
    REQUIRE(!c.messages.empty());
    const auto& hello = std::get<schema::HelloMessage>(c.messages.front().body);
    CHECK(schema::run_meta_to_json(hello.meta) == schema::run_meta_to_json(meta));
    const std::uint64_t n = plan.events();
    REQUIRE(c.events.size() == n);
    REQUIRE(c.events.ids.size() == (plan.ids ? n : 0));
    std::uint64_t bad = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
        bad += test::same_bits(c.events.events[i], test::synthetic_event(kSeed, i)) ? 0 : 1;
        if (plan.ids) {
            bad += test::same_bits(c.events.ids[i], test::synthetic_ids(i, kParticles)) ? 0 : 1;
        }
    }
    CHECK(bad == 0);
    const auto times = plan.frame_times();
    REQUIRE(c.frames.size() == times.size());
    REQUIRE(c.ledger.size() == times.size());
    for (std::size_t k = 0; k < times.size(); ++k) {
        const auto want = test::synthetic_frame(kSeed, k, times[k], kParticles);
        CHECK(test::same_bits(c.frames[k].time, want.time));
        CHECK(c.frames[k].position == want.position);
        CHECK(c.frames[k].velocity == want.velocity);
        CHECK(test::same_bits(c.ledger[k], test::synthetic_ledger(kSeed, k, times[k])));
    }
    REQUIRE(c.bye);
    CHECK(c.bye->complete);
    CHECK(c.bye->reason == "complete");
    CHECK(c.bye->end_time == 1.5);
    CHECK(c.bye->events == n);
    CHECK(c.bye->frames == times.size());
    CHECK(c.bye->ledger_rows == times.size());
    // Sequence numbers: 0, 1, 2, ... without a hole; the bye's is the count before it.
    for (std::size_t k = 0; k < c.messages.size(); ++k) {
        CHECK(c.messages[k].header.sequence == k);
    }
}

void run_round_trip(const std::string& endpoint_for_rx, const Plan& plan,
                    recorder::StreamSinkOptions options, std::vector<std::size_t> want_sizes) {
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    recorder::StreamReceiver rx({.endpoint = endpoint_for_rx});
    std::exception_ptr error;
    std::thread sender([&] {
        try {
            recorder::StreamSink sink(rx.endpoint(), options);
            plan.play(sink, meta);
        } catch (...) {
            error = std::current_exception();
        }
    });
    const Collected c = collect(rx);
    sender.join();
    if (error) {
        std::rethrow_exception(error);
    }
    check_against_plan(c, plan, meta);
    CHECK(c.event_message_sizes == want_sizes);
    CHECK(rx.stats().rejected == 0);
    CHECK(rx.stats().gaps == 0);
}

} // namespace

TEST_CASE("Stream endpoint specs: PUSH by default, pub: binds", "[unit]") {
    using recorder::StreamEndpoint;
    using recorder::StreamMode;
    const auto a = StreamEndpoint::parse("tcp://127.0.0.1:5555");
    CHECK(a.mode == StreamMode::push_connect);
    CHECK(a.address == "tcp://127.0.0.1:5555");
    const auto b = StreamEndpoint::parse("pub:ipc:///tmp/x.sock");
    CHECK(b.mode == StreamMode::pub_bind);
    CHECK(b.address == "ipc:///tmp/x.sock");
    CHECK(b.to_string() == "pub:ipc:///tmp/x.sock");
    CHECK(StreamEndpoint::parse("pub:tcp://127.0.0.1:*").address == "tcp://127.0.0.1:*");
    for (const char* bad :
         {"", "udp://1.2.3.4:5", "tcp://127.0.0.1", "tcp://127.0.0.1:0", "tcp://127.0.0.1:70000",
          "tcp://127.0.0.1:*", "ipc://", "sub:tcp://127.0.0.1:5", "tcp://:5"}) {
        CAPTURE(bad);
        CHECK_THROWS_AS(StreamEndpoint::parse(bad), ConfigError);
    }
    CHECK_THROWS_WITH(StreamEndpoint::parse("tcp://127.0.0.1:*"),
                      Catch::Contains("only allowed where the socket binds"));
}

TEST_CASE("StreamSink options and meta are checked", "[unit]") {
    CHECK_THROWS_AS(recorder::StreamSink("tcp://127.0.0.1:5", {.batch_events = 0}), ConfigError);
    CHECK_THROWS_AS(recorder::StreamSink("tcp://127.0.0.1:5", {.high_water_mark = 0}), ConfigError);
    recorder::StreamSink sink("tcp://127.0.0.1:9", {.linger = 0ms});
    schema::RunMeta meta = test::stream_meta(kSeed, 3);
    meta.schema_version = 7;
    CHECK_THROWS_AS(sink.begin_run(meta), SchemaMismatch);
    meta = test::stream_meta(kSeed, 3);
    meta.run_id = "xyz";
    CHECK_THROWS_AS(sink.begin_run(meta), SchemaMismatch);
    CHECK_THROWS_AS(sink.write_events(test::synthetic_batch(kSeed, 0, 3, false, 3)), InternalError);
}

TEST_CASE("A PUSH stream that no receiver ever connected to ends with an IoError",
          "[integration]") {
    // Nothing listens at the address: the messages wait in ZeroMQ's queue and are dropped when
    // the socket closes, so the run must not end as if it had been delivered.
    const auto dir = test::fresh_temp_dir("stream-nobody");
    recorder::StreamSink sink(test::ipc_endpoint(dir, "nobody.sock"),
                              {.linger = 100ms, .bye_timeout = 100ms});
    sink.begin_run(test::stream_meta(kSeed, 3));
    sink.write_events(test::synthetic_batch(kSeed, 0, 10, false, 3));
    recorder::RunStatus status;
    status.complete = true;
    CHECK_THROWS_WITH(sink.end_run(status), Catch::Contains("no receiver connected"));
    CHECK_FALSE(sink.stats().receiver_closed);
    std::filesystem::remove_all(dir);
}

TEST_CASE("A run streams PUSH -> PULL over ipc bit for bit, re-batched", "[integration]") {
    const auto dir = test::fresh_temp_dir("stream-ipc");
    // Uneven engine batches: 5000 splits into 4096 + 904, small ones are merged, a frame forces
    // out the partial batch.
    const Plan plan{{5000, 10, 20, 3000, 8192, 1}, GENERATE(false, true)};
    CAPTURE(plan.ids);
    run_round_trip(test::ipc_endpoint(dir, "rx.sock"), plan, {.batch_events = 4096},
                   {4096, 904 + 10, 20 + 3000, 4096, 4096, 1});
    std::filesystem::remove_all(dir);
}

TEST_CASE("A run streams over tcp loopback with a system-chosen port", "[integration]") {
    {
        recorder::StreamReceiver probe({.endpoint = "tcp://127.0.0.1:*"});
        const std::string ep = probe.endpoint();
        CHECK(ep.rfind("tcp://127.0.0.1:", 0) == 0);
        CHECK(ep.find('*') == std::string::npos);
    }
    // batch 128: 100 + 28 | 128 | 44 (the frame after batch 1 flushes) | 128 | 128 | 44 (end).
    const Plan plan{{100, 200, 300}, true};
    run_round_trip("tcp://127.0.0.1:*", plan, {.batch_events = 128}, {128, 128, 44, 128, 128, 44});
}

TEST_CASE("A slow consumer on PUSH/PULL loses nothing: the sender waits", "[integration]") {
    const auto dir = test::fresh_temp_dir("stream-slow");
    const schema::RunMeta meta = test::stream_meta(kSeed, 4);
    recorder::StreamReceiver rx(
        {.endpoint = test::ipc_endpoint(dir, "slow.sock"), .high_water_mark = 2});
    constexpr std::size_t kMessages = 150;
    constexpr std::size_t kBatch = 1000; // ≈ 38 KB per message
    std::atomic<std::size_t> sent_batches{0};
    std::exception_ptr error;
    std::thread sender([&] {
        try {
            recorder::StreamSink sink(rx.endpoint(),
                                      {.batch_events = kBatch, .high_water_mark = 2});
            sink.begin_run(meta);
            for (std::size_t b = 0; b < kMessages; ++b) {
                sink.write_events(test::synthetic_batch(kSeed, b * kBatch, kBatch, false, 4));
                sent_batches.store(b + 1);
            }
            sink.end_run({});
        } catch (...) {
            error = std::current_exception();
        }
    });
    // Let the sender run ahead: with both high-water marks at 2 it must stop far short of the
    // end (the kernel's socket buffers hold a few more 38 KB messages).
    std::this_thread::sleep_for(300ms);
    const std::size_t ahead = sent_batches.load();
    const Collected c = collect(rx, 5s, 1ms);
    sender.join();
    if (error) {
        std::rethrow_exception(error);
    }
    CAPTURE(ahead, rx.stats().gaps, rx.stats().missed, rx.stats().rejected, rx.stats().last_error,
            c.messages.size());
    CHECK(ahead < kMessages);
    REQUIRE(c.events.size() == kMessages * kBatch);
    std::uint64_t bad = 0;
    for (std::uint64_t i = 0; i < c.events.size(); ++i) {
        bad += test::same_bits(c.events.events[i], test::synthetic_event(kSeed, i)) ? 0 : 1;
    }
    CHECK(bad == 0);
    REQUIRE(c.bye);
    CHECK(c.bye->events == kMessages * kBatch);
    CHECK(rx.stats().gaps == 0);
    CHECK(rx.stats().missed == 0);
    std::filesystem::remove_all(dir);
}

TEST_CASE("PUB mode repeats the hello and a subscriber that joined first misses nothing",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("stream-pub");
    const std::string ep = test::ipc_endpoint(dir, "pub.sock");
    const schema::RunMeta meta = test::stream_meta(kSeed, 4);
    // The SUB connects before the PUB exists (ipc path known in advance); ZeroMQ reconnects
    // every 100 ms and the sink waits join_wait after binding.
    recorder::StreamReceiver rx(
        {.endpoint = ep, .mode = recorder::ReceiveMode::sub_connect, .high_water_mark = 10000});
    std::exception_ptr error;
    constexpr std::size_t kBatches = 30;
    std::thread sender([&] {
        try {
            recorder::StreamSink sink("pub:" + ep, {.batch_events = 10,
                                                    .high_water_mark = 10000,
                                                    .join_wait = 500ms,
                                                    .hello_interval = 20ms});
            sink.begin_run(meta);
            for (std::size_t b = 0; b < kBatches; ++b) {
                sink.write_events(test::synthetic_batch(kSeed, b * 10, 10, false, 4));
                std::this_thread::sleep_for(5ms);
            }
            sink.end_run({});
        } catch (...) {
            error = std::current_exception();
        }
    });
    const Collected c = collect(rx, 5s);
    sender.join();
    if (error) {
        std::rethrow_exception(error);
    }
    REQUIRE(c.bye);
    // Every message from the first one seen to the bye arrived or was counted missing.
    const auto& tracker = rx.tracker();
    CHECK(tracker.received() + tracker.lost() ==
          c.messages.back().header.sequence - tracker.first_sequence() + 1);
    CHECK(tracker.first_sequence() == 0); // joined before the first hello
    CHECK(rx.stats().missed == 0);
    CHECK(c.events.size() == kBatches * 10);
    // 30 sends 5 ms apart with a 20 ms hello interval: several repeated hellos, same run id.
    CHECK(c.hellos >= 3);
    for (const auto& m : c.messages) {
        CHECK(m.header.run_id == schema::RunId::from_hex(meta.run_id));
    }
    std::filesystem::remove_all(dir);
}
