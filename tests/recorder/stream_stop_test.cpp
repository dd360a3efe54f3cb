// How a lossless stream ends early: the receiver closing its end during the run (drumbeat-record
// stopping on a full disk), a signal while a send is blocked (the stop flag), a failing sink
// inside a FanOutSink; and the bind rule of every socket drumbeat binds.
#include "drumbeat/recorder/fan_out_sink.hpp"
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "stream_test_support.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <csignal>
#include <pthread.h>

using namespace drumbeat;
using namespace std::chrono_literals;

namespace {

constexpr std::uint64_t kSeed = 4242;
constexpr std::uint32_t kParticles = 6;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::atomic<bool> g_stop{false};

extern "C" void set_stop(int /*signal*/) {
    g_stop.store(true);
}

/// Throws IoError from write_events (a stream whose receiver left, a full disk).
class WriteFailingSink final : public recorder::EventSink {
public:
    void begin_run(const schema::RunMeta&) override {}
    void write_events(const schema::EventBatch&) override { throw IoError("receiver gone (test)"); }
    void write_frame(const schema::Frame&) override {}
    void write_ledger(const schema::LedgerRecord&) override {}
    void flush() override {}
    void end_run(const recorder::RunStatus&) override { ++ended; }
    int ended = 0;
};

/// Takes two event batches, then fails like a full disk.
class DiskFullSink final : public recorder::EventSink {
public:
    void begin_run(const schema::RunMeta&) override {}
    void write_events(const schema::EventBatch&) override {
        if (++m_batches > 2) {
            throw IoError("file sink run.h5: No space left on device (test)");
        }
    }
    void write_frame(const schema::Frame&) override {}
    void write_ledger(const schema::LedgerRecord&) override {}
    void flush() override {}
    void end_run(const recorder::RunStatus&) override {}

private:
    int m_batches = 0;
};

} // namespace

TEST_CASE("A recorder whose sink fails closes its receiver: the sender stops at once",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("stream-stop-sink-error");
    DiskFullSink sink;
    const auto t0 = Clock::now();
    std::string error;
    recorder::RecordResult result;
    try {
        // send_timeout 20 s: before the recorder closed its receiver on a sink error, the sender
        // waited it out and failed with "the receiver took nothing for 20000 ms".
        result = test::record_through_stream(
            [](recorder::EventSink& out) {
                out.begin_run(test::stream_meta(kSeed, kParticles));
                for (std::uint64_t b = 0; b < 100000; ++b) {
                    out.write_events(test::synthetic_batch(kSeed, 100 * b, 100, false, kParticles));
                }
            },
            sink, dir, {.batch_events = 100, .high_water_mark = 4, .send_timeout = 20s});
    } catch (const IoError& e) {
        error = e.what();
    }
    INFO(error);
    CHECK_THAT(error, Catch::Contains("the receiver closed the connection during the run"));
    CHECK(seconds_since(t0) < 10.0);
    std::filesystem::remove_all(dir);
}

TEST_CASE("A lossless sender blocked on a receiver that closes its end fails at once",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("stream-stop-closed");
    recorder::StreamReceiver rx(
        {.endpoint = test::ipc_endpoint(dir, "rx.sock"), .high_water_mark = 2});
    // send_timeout 10 s: before the receiver's close was noticed, the sender sat out the whole
    // timeout (messages queue for a reconnection that never comes) and then failed with
    // "the receiver took nothing for 10000 ms".
    recorder::StreamSink sink(rx.endpoint(),
                              {.batch_events = 100, .high_water_mark = 2, .send_timeout = 10s});
    sink.begin_run(test::stream_meta(kSeed, kParticles));
    auto hello = rx.receive(5s);
    REQUIRE(hello);
    REQUIRE(hello->type() == schema::WireType::hello);
    Clock::time_point closed_at{};
    std::thread closer([&] {
        std::this_thread::sleep_for(500ms); // the sender is blocked at its high-water mark by now
        closed_at = Clock::now();
        rx.close(); // what drumbeat-record does when it stops recording
    });
    std::string error;
    std::uint64_t sent = 0;
    try {
        for (; sent < 100000; ++sent) {
            sink.write_events(test::synthetic_batch(kSeed, 100 * sent, 100, false, kParticles));
        }
    } catch (const IoError& e) {
        error = e.what();
    }
    closer.join();
    const double after_close = seconds_since(closed_at);
    INFO(error << " after " << sent << " batches");
    CHECK_THAT(error, Catch::Contains("the receiver closed the connection during the run"));
    CHECK(after_close < 3.0);
    const auto t0 = Clock::now();
    CHECK_NOTHROW(sink.end_run({.complete = false, .reason = "test"})); // closes, no bye, no wait
    CHECK(seconds_since(t0) < 1.0);
    std::filesystem::remove_all(dir);
}

TEST_CASE("A signal with the stop flag set ends a blocked send cleanly (no EINTR error)",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("stream-stop-signal");
    struct sigaction action {};
    struct sigaction previous {};
    action.sa_handler = &set_stop;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0; // as drumbeat-sim: no SA_RESTART
    REQUIRE(sigaction(SIGUSR1, &action, &previous) == 0);
    g_stop.store(false);
    // Nobody listens: the PUSH queues its high-water mark and then blocks (send_timeout 60 s,
    // as drumbeat-sim). Before the stop flag, the signal made the blocked send throw
    // IoError("... send failed: Interrupted system call").
    recorder::StreamSink sink(
        test::ipc_endpoint(dir, "nobody.sock"),
        {.batch_events = 10, .high_water_mark = 1, .send_timeout = 60s, .stop = &g_stop});
    sink.begin_run(test::stream_meta(kSeed, kParticles));
    const pthread_t self = pthread_self();
    std::thread signaller([self] {
        std::this_thread::sleep_for(300ms);
        pthread_kill(self, SIGUSR1);
    });
    const auto t0 = Clock::now();
    std::uint64_t batches = 0;
    CHECK_NOTHROW([&] {
        for (; batches < 200 && sink.stats().dropped_after_stop == 0; ++batches) {
            sink.write_events(test::synthetic_batch(kSeed, 10 * batches, 10, false, kParticles));
        }
    }());
    signaller.join();
    CHECK(seconds_since(t0) < 5.0);
    CHECK(g_stop.load());
    CHECK(sink.stats().dropped_after_stop >= 1);
    // Later messages are dropped at once, and end_run neither blocks nor throws.
    const auto t1 = Clock::now();
    CHECK_NOTHROW(sink.write_events(test::synthetic_batch(kSeed, 5000, 10, false, kParticles)));
    CHECK_NOTHROW(sink.end_run({.complete = false, .reason = "stopped by SIGUSR1"}));
    CHECK(seconds_since(t1) < 1.0);
    sigaction(SIGUSR1, &previous, nullptr);
    std::filesystem::remove_all(dir);
}

TEST_CASE("FanOutSink: a sink failing mid-run ends every sink with the error as the reason",
          "[unit]") {
    recorder::FanOutSink fan;
    auto memory = std::make_unique<recorder::MemorySink>();
    auto failing = std::make_unique<WriteFailingSink>();
    const auto* m = memory.get();
    const auto* f = failing.get();
    fan.add(std::move(memory));
    fan.add(std::move(failing));
    fan.begin_run(schema::RunMeta{});
    schema::EventBatch batch;
    batch.events.resize(2);
    CHECK_THROWS_WITH(fan.write_events(batch), "receiver gone (test)");
    REQUIRE(m->status().has_value());
    CHECK_FALSE(m->status()->complete);
    CHECK(m->status()->reason == "receiver gone (test)");
    CHECK(f->ended == 1); // the failed sink is ended too, so it closes what it can
    // Nothing reaches the sinks any more; end_run is a no-op.
    CHECK_NOTHROW(fan.write_frame(schema::Frame{}));
    CHECK_NOTHROW(fan.end_run({}));
    CHECK(m->frames().empty());
    CHECK(f->ended == 1);
}

TEST_CASE("Binds: loopback and ipc by default, other interfaces only with allow_remote", "[unit]") {
    using recorder::StreamEndpoint;
    for (const char* local : {"ipc:///tmp/x.sock", "inproc://x", "tcp://127.0.0.1:5555",
                              "tcp://127.1.2.3:*", "tcp://localhost:5555", "tcp://[::1]:5555"}) {
        CAPTURE(local);
        CHECK(StreamEndpoint::is_local(local));
        CHECK_NOTHROW(StreamEndpoint::check_bind(local, false, "--listen"));
    }
    for (const char* remote :
         {"tcp://0.0.0.0:5555", "tcp://*:5555", "tcp://eth0:5555", "tcp://192.168.1.10:5555",
          "tcp://127.0.0.1.example.com:5555", "tcp://127.0.0.256:5555", "tcp://127..0.1:5555",
          "tcp://[::]:5555", "udp://127.0.0.1:5555"}) {
        CAPTURE(remote);
        CHECK_FALSE(StreamEndpoint::is_local(remote));
        CHECK_THROWS_WITH(StreamEndpoint::check_bind(remote, false, "--listen"),
                          Catch::StartsWith("--listen: '") &&
                              Catch::Contains("is reachable from other machines") &&
                              Catch::Contains("--allow-remote"));
        CHECK_NOTHROW(StreamEndpoint::check_bind(remote, true, "--listen"));
    }
    CHECK(StreamEndpoint::bind_address("tcp://localhost:*") == "tcp://127.0.0.1:*");
    CHECK(StreamEndpoint::bind_address("tcp://127.0.0.1:5") == "tcp://127.0.0.1:5");

    // The sockets apply the rule themselves.
    CHECK_THROWS_AS(recorder::StreamReceiver({.endpoint = "tcp://0.0.0.0:*"}), ConfigError);
    CHECK_THROWS_AS(recorder::StreamSink("pub:tcp://0.0.0.0:*", {.join_wait = 0ms}), ConfigError);
    CHECK_NOTHROW(recorder::StreamReceiver({.endpoint = "tcp://0.0.0.0:*", .allow_remote = true}));
}

TEST_CASE("tcp://localhost binds (as 127.0.0.1) and a sender connects to it", "[integration]") {
    // ZeroMQ binds interface names and addresses, not host names: "No such device" before.
    recorder::StreamReceiver rx({.endpoint = "tcp://localhost:*"});
    CHECK_THAT(rx.endpoint(), Catch::StartsWith("tcp://127.0.0.1:"));
    recorder::StreamSink pub("pub:tcp://localhost:*", {.join_wait = 0ms});
    CHECK_THAT(pub.endpoint(), Catch::StartsWith("tcp://127.0.0.1:"));
    const std::string port = rx.endpoint().substr(rx.endpoint().rfind(':'));
    recorder::StreamSink tx("tcp://localhost" + port, {.linger = 0ms});
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    tx.begin_run(meta);
    auto hello = rx.receive(5s);
    REQUIRE(hello);
    CHECK(hello->type() == schema::WireType::hello);
}
