// StreamReceiver: gaps counted exactly from sequence numbers (a test-only
// sender drops known messages, on PUSH/PULL and on PUB/SUB), and malformed, truncated and
// wrong-version messages rejected, counted and logged while later valid messages still arrive.
#include "drumbeat/schema/error.hpp"
#include "stream_test_support.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <set>

using namespace drumbeat;
using namespace std::chrono_literals;

namespace {

constexpr std::uint64_t kSeed = 9;

/// Encodes hello, then `n` events messages of 5 events, then bye; returns them all (sequence k
/// at index k), so that a test can choose which to send.
std::vector<schema::WireMessage> encoded_stream(const schema::RunMeta& meta, std::size_t n) {
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    std::vector<schema::WireMessage> out;
    out.push_back(enc.hello(meta));
    for (std::size_t k = 0; k < n; ++k) {
        out.push_back(enc.events(test::synthetic_batch(kSeed, 5 * k, 5, false, 3)));
    }
    schema::StreamTotals totals;
    totals.complete = true;
    totals.events = 5 * n;
    out.push_back(enc.bye(totals));
    return out;
}

std::size_t drain_until_bye(recorder::StreamReceiver& rx, std::vector<std::uint64_t>& seqs) {
    for (int guard = 0; guard < 100000; ++guard) {
        auto m = rx.receive(5s);
        if (!m) {
            break;
        }
        seqs.push_back(m->header.sequence);
        if (m->type() == schema::WireType::bye) {
            break;
        }
    }
    return seqs.size();
}

} // namespace

TEST_CASE("PUSH/PULL: gaps left by a sender that skips messages are counted exactly",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("rx-gaps-pull");
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    recorder::StreamReceiver rx({.endpoint = test::ipc_endpoint(dir, "rx.sock")});
    const auto stream = encoded_stream(meta, 100);
    // Skip sequences 5,6,7 (one gap of 3), 40 (1), 77 and 78 (2): 3 gaps, 6 messages.
    const std::set<std::uint64_t> skip = {5, 6, 7, 40, 77, 78};
    test::RawSender tx(rx.endpoint());
    for (std::uint64_t k = 0; k < stream.size(); ++k) {
        if (!skip.count(k)) {
            tx.send(stream[k]);
        }
    }
    std::vector<std::uint64_t> seqs;
    drain_until_bye(rx, seqs);
    CHECK(seqs.size() == stream.size() - skip.size());
    CHECK(rx.stats().received == stream.size() - skip.size());
    CHECK(rx.stats().gaps == 3);
    CHECK(rx.stats().missed == 6);
    CHECK(rx.stats().rejected == 0);
    CHECK(rx.tracker().lost() == 6);
    std::filesystem::remove_all(dir);
}

TEST_CASE("PUB/SUB: a late joiner counts exactly the messages dropped after it joined",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("rx-gaps-sub");
    const std::string ep = test::ipc_endpoint(dir, "pub.sock");
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    test::RawSender tx(ep, zmq::socket_type::pub);
    recorder::StreamReceiver rx(
        {.endpoint = ep, .mode = recorder::ReceiveMode::sub_connect, .high_water_mark = 100000});
    // Slow joiner: repeat the hello (same run id, next sequence) until the subscriber has one.
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    std::uint64_t joined_at = 0;
    bool joined = false;
    for (int attempt = 0; attempt < 250 && !joined; ++attempt) {
        const std::uint64_t seq = enc.next_sequence();
        tx.send(enc.hello(meta));
        if (auto m = rx.receive(20ms)) {
            joined = true;
            joined_at = m->header.sequence;
            CHECK(m->type() == schema::WireType::hello);
            CHECK(joined_at <= seq);
        }
    }
    REQUIRE(joined);
    // Drain any hello still in flight, then send 60 events messages, dropping known ones.
    while (auto m = rx.receive(50ms)) {
    }
    const std::uint64_t before = rx.stats().missed;
    const std::uint64_t first = enc.next_sequence();
    const std::set<std::uint64_t> skip = {first + 0,  first + 10, first + 11, first + 30,
                                          first + 31, first + 32, first + 33};
    for (std::uint64_t k = 0; k < 60; ++k) {
        auto msg = enc.events(test::synthetic_batch(kSeed, 5 * k, 5, false, 3));
        if (!skip.count(first + k)) {
            tx.send(msg);
        }
    }
    tx.send(enc.bye({}));
    std::vector<std::uint64_t> seqs;
    drain_until_bye(rx, seqs);
    CHECK(seqs.size() == 60 - skip.size() + 1);
    CHECK(rx.stats().missed - before == skip.size());
    CHECK(rx.stats().gaps == 3);
    CHECK(rx.tracker().first_sequence() == joined_at);
    std::filesystem::remove_all(dir);
}

TEST_CASE("Garbage, truncated and wrong-version messages are rejected, valid ones still arrive",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("rx-garbage");
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    recorder::StreamReceiver rx(
        {.endpoint = test::ipc_endpoint(dir, "rx.sock"), .log_interval = 60s});
    const auto stream = encoded_stream(meta, 2);
    test::RawSender tx(rx.endpoint());

    tx.send(stream[0]);               // hello
    tx.send_text({"garbage"});        // 1 part
    tx.send_text({"events", "DRMB"}); // truncated header
    schema::WireMessage wrong_version = stream[1];
    wrong_version[1][4] = std::byte{3}; // schema version 3
    tx.send(wrong_version);
    schema::WireMessage truncated = stream[1];
    truncated[2].resize(truncated[2].size() - 8); // time column one event short
    tx.send(truncated);
    schema::WireMessage flipped = stream[1];
    flipped[3][5] ^= std::byte{0x40}; // one payload bit: checksum
    tx.send(flipped);
    tx.send_text(std::vector<std::string>(20, "x")); // too many parts
    tx.send(stream[1]);
    tx.send(stream[2]);
    tx.send(stream[3]); // bye

    std::vector<std::uint64_t> seqs;
    drain_until_bye(rx, seqs);
    CHECK(seqs == std::vector<std::uint64_t>{0, 1, 2, 3});
    CHECK(rx.stats().rejected == 6);
    CHECK(rx.stats().received == 4);
    CHECK(rx.stats().gaps == 0);
    CHECK_THAT(rx.stats().last_error, Catch::Contains("parts"));
    std::filesystem::remove_all(dir);
}

TEST_CASE("A wrong-version message names the version", "[integration]") {
    const auto dir = test::fresh_temp_dir("rx-version");
    const schema::RunMeta meta = test::stream_meta(kSeed, 3);
    recorder::StreamReceiver rx(
        {.endpoint = test::ipc_endpoint(dir, "rx.sock"), .log_rejections = false});
    auto hello = encoded_stream(meta, 0)[0];
    hello[1][4] = std::byte{2};
    test::RawSender tx(rx.endpoint());
    tx.send(hello);
    CHECK_FALSE(rx.receive(300ms));
    CHECK(rx.stats().rejected == 1);
    CHECK_THAT(rx.stats().last_error, Catch::Contains("version 2"));
    std::filesystem::remove_all(dir);
}

TEST_CASE("receive() returns nothing on timeout, bounded in time", "[unit]") {
    recorder::StreamReceiver rx({.endpoint = "tcp://127.0.0.1:*"});
    const auto t0 = std::chrono::steady_clock::now();
    CHECK_FALSE(rx.receive(50ms));
    const auto waited = std::chrono::steady_clock::now() - t0;
    CHECK(waited >= 45ms);
    CHECK(waited < 2s);
    CHECK_THROWS_AS(recorder::StreamReceiver({.endpoint = "tcp://127.0.0.1"}), ConfigError);
    CHECK_THROWS_AS(recorder::StreamReceiver({.endpoint = rx.endpoint()}), IoError); // in use
}

TEST_CASE("A SUB receiver knows when it has connected to a pub: sender", "[integration]") {
    const auto dir = test::fresh_temp_dir("rx-connected");
    const std::string ep = test::ipc_endpoint(dir, "pub.sock");
    recorder::StreamReceiver rx({.endpoint = ep, .mode = recorder::ReceiveMode::sub_connect});
    CHECK_FALSE(rx.wait_connected(300ms)); // nothing is bound there yet
    const recorder::StreamSink pub("pub:" + ep, {});
    CHECK(rx.wait_connected(10s));
    CHECK(rx.wait_connected(0ms)); // stays true
    rx.close();
    recorder::StreamReceiver pull({.endpoint = test::ipc_endpoint(dir, "pull.sock")});
    CHECK(pull.wait_connected(0ms)); // a bound PULL has nothing to wait for
    std::filesystem::remove_all(dir);
}
