// Wire codec round trips (wire_encoder.hpp, wire_decoder.hpp): every message type bit for bit,
// the documented byte layout checked against hand-written offsets, CRC-32 against its published
// check value, and (hidden, [.slow]) encode+decode throughput.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_checksum.hpp"
#include "drumbeat/schema/wire_decoder.hpp"
#include "drumbeat/schema/wire_encoder.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <random>
#include <string>

using namespace drumbeat::schema;

namespace {

const RunId kRun = RunId::from_hex("00112233445566778899AABBCCDDEEFF");

EventBatch random_batch(std::size_t n, bool ids, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::uniform_real_distribution<double> dt(0.0, 1e-4);
    EventBatch b;
    double t = 1.0;
    for (std::size_t k = 0; k < n; ++k) {
        CollisionEvent e{};
        t += (k % 7 == 3) ? 0.0 : dt(rng); // some equal times: allowed (non-decreasing)
        e.time = t;
        e.position[0] = u(rng);
        e.position[1] = u(rng);
        e.position[2] = u(rng) + 1.0f;
        e.energy_normal = std::abs(u(rng)) * 1e-3f;
        e.energy_tangential = std::abs(u(rng)) * 1e-4f;
        e.energy_rolling = (k % 5 == 0) ? 0.0f : std::abs(u(rng)) * 1e-6f;
        e.impact_speed = std::abs(u(rng));
        e.pair = static_cast<std::uint8_t>(rng() % 9);
        e.kind = (k % 3 == 0) ? EventKind::segment : EventKind::closed;
        b.events.push_back(e);
        if (ids) {
            b.ids.push_back({static_cast<std::uint32_t>(rng()), k % 4 == 0 ? kWallId : 7u});
        }
    }
    return b;
}

RunMeta small_meta() {
    return drumbeat::test::RunMetaBuilder()
        .current_schema()
        .run_id(kRun.to_hex())
        .scene_json(R"({"name":"wire-test"})")
        .software_version(kSoftwareVersion)
        .seed(42)
        .drum(0.3, 0.1)
        .speed(4.18879020478639)
        .intervals(0.05, 0.01)
        .species(
            {{"media", "media", "steel", 0.01, 7800.0}, {"ore", "abrasive", "rock", 0.004, 2650.0}})
        .particles({0, 1, 1})
        .build();
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

} // namespace

TEST_CASE("CRC-32 matches its published check value", "[unit]") {
    const std::string check = "123456789";
    CHECK(WireChecksum::of(std::as_bytes(std::span(check.data(), check.size()))) == 0xCBF43926u);
    CHECK(WireChecksum::of({}) == 0u);
    // Incremental updates over any split (and the slicing-by-8 path) give the same value.
    const std::string long_text = "The quick brown fox jumps over the lazy dog";
    const auto bytes = std::as_bytes(std::span(long_text.data(), long_text.size()));
    CHECK(WireChecksum::of(bytes) == 0x414FA339u);
    WireChecksum split;
    split.update(bytes.first(13));
    split.update(bytes.subspan(13));
    CHECK(split.value() == 0x414FA339u);
}

TEST_CASE("Run ids are 32 hex digits, lowercase when printed", "[unit]") {
    CHECK(kRun.to_hex() == "00112233445566778899aabbccddeeff");
    CHECK(kRun.bytes[0] == 0x00);
    CHECK(kRun.bytes[15] == 0xFF);
    CHECK_THROWS_AS(RunId::from_hex("0011"), drumbeat::SchemaMismatch);
    CHECK_THROWS_AS(RunId::from_hex("g0112233445566778899aabbccddeeff"), drumbeat::SchemaMismatch);
}

TEST_CASE("Event message layout matches the documented bytes", "[unit]") {
    WireEncoder enc(kRun, 5);
    const EventBatch batch = random_batch(3, true, 1);
    const WireMessage m = enc.events(batch);
    REQUIRE(m.size() == 11);
    CHECK(std::string(reinterpret_cast<const char*>(m[0].data()), m[0].size()) == "events");
    const WirePart& h = m[1];
    REQUIRE(h.size() == 64);
    const std::vector<unsigned> head = {'D', 'R', 'M', 'B', 1, 0, 0, 0, 2, 0, 1, 0};
    for (std::size_t k = 0; k < head.size(); ++k) {
        CHECK(static_cast<unsigned>(h[k]) == head[k]);
    }
    for (std::size_t k = 0; k < 16; ++k) {
        CHECK(static_cast<unsigned>(h[12 + k]) == kRun.bytes[k]);
    }
    CHECK(static_cast<unsigned>(h[32]) == 5); // sequence 5, little endian
    for (std::size_t k = 33; k < 40; ++k) {
        CHECK(static_cast<unsigned>(h[k]) == 0);
    }
    double t_begin = 0;
    double t_end = 0;
    std::memcpy(&t_begin, h.data() + 40, 8);
    std::memcpy(&t_end, h.data() + 48, 8);
    CHECK(t_begin == batch.events[0].time);
    CHECK(t_end == batch.events[2].time);
    CHECK(static_cast<unsigned>(h[56]) == 3);
    // Columns: sizes per event 8, 12, 1, 4, 4, 4, 4, 1, 8.
    const std::vector<std::size_t> widths = {8, 12, 1, 4, 4, 4, 4, 1, 8};
    for (std::size_t c = 0; c < widths.size(); ++c) {
        CHECK(m[2 + c].size() == 3 * widths[c]);
    }
    double t1 = 0;
    std::memcpy(&t1, m[2].data() + 8, 8);
    CHECK(t1 == batch.events[1].time);
    float z2 = 0;
    std::memcpy(&z2, m[3].data() + 12 * 2 + 8, 4);
    CHECK(z2 == batch.events[2].position[2]);
    CHECK(static_cast<unsigned>(m[4][1]) == batch.events[1].pair);
    CHECK(static_cast<unsigned>(m[9][0]) == 1u); // event 0 is a segment
    std::uint32_t second0 = 0;
    std::memcpy(&second0, m[10].data() + 4, 4);
    CHECK(second0 == batch.ids[0].second);
    // The checksum field is the CRC of header-minus-field + (u64 length, bytes) of each column.
    WireChecksum crc;
    crc.update(std::span(h).first(28));
    crc.update(std::span(h).subspan(32));
    for (std::size_t c = 2; c < m.size(); ++c) {
        std::uint64_t len = m[c].size();
        crc.update(std::as_bytes(std::span(&len, 1)));
        crc.update(m[c]);
    }
    std::uint32_t stored = 0;
    std::memcpy(&stored, h.data() + 28, 4);
    CHECK(stored == crc.value());
}

TEST_CASE("Events round trip bit for bit, with and without ids", "[unit]") {
    const WireDecoder dec;
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{1000}}) {
        for (const bool ids : {false, true}) {
            INFO("n = " << n << ", ids = " << ids);
            WireEncoder enc(kRun);
            const EventBatch in = random_batch(n, ids, static_cast<std::uint32_t>(n + ids));
            const WireMessage m = enc.events(in);
            // An empty batch has no ids to send (EventBatch::has_ids() is false).
            const bool sent_ids = ids && n > 0;
            CHECK(m.size() == (sent_ids ? 11u : 10u));
            const DecodedMessage out = dec.decode(m);
            CHECK(out.type() == WireType::events);
            CHECK(out.header.run_id == kRun);
            CHECK(out.header.count == n);
            CHECK(out.header.has_ids() == sent_ids);
            const auto& batch = std::get<EventsMessage>(out.body).batch;
            CHECK(same_bytes(batch.events, in.events));
            CHECK(same_bytes(batch.ids, in.ids));
        }
    }
}

TEST_CASE("A 100k-event batch round trips, also from part views", "[unit]") {
    const EventBatch in = random_batch(100'000, true, 99);
    WireEncoder enc(kRun);
    const WireMessage m = enc.events(in);
    std::vector<WirePartView> views(m.begin(), m.end());
    const DecodedMessage out = WireDecoder().decode(std::span<const WirePartView>(views));
    const auto& batch = std::get<EventsMessage>(out.body).batch;
    CHECK(same_bytes(batch.events, in.events));
    CHECK(same_bytes(batch.ids, in.ids));
    CHECK(out.header.t_begin == in.events.front().time);
    CHECK(out.header.t_end == in.events.back().time);
}

TEST_CASE("Frames round trip bit for bit, including the empty frame", "[unit]") {
    const WireDecoder dec;
    std::mt19937 rng(3);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2000}}) {
        INFO("particles = " << n);
        Frame in;
        in.time = 0.05 * static_cast<double>(n + 1);
        for (std::size_t k = 0; k < 3 * n; ++k) {
            in.position.push_back(g(rng));
            in.velocity.push_back(g(rng));
        }
        WireEncoder enc(kRun);
        const WireMessage m = enc.frame(in);
        REQUIRE(m.size() == 5);
        CHECK(m[3].size() == 12 * n);
        const DecodedMessage out = dec.decode(m);
        const Frame& f = std::get<FrameMessage>(out.body).frame;
        CHECK(f.time == in.time);
        CHECK(out.header.count == n);
        CHECK(same_bytes(f.position, in.position));
        CHECK(same_bytes(f.velocity, in.velocity));
    }
    WireEncoder enc(kRun);
    Frame ragged;
    ragged.position = {1.0f, 2.0f};
    ragged.velocity = {1.0f, 2.0f};
    CHECK_THROWS_AS(enc.frame(ragged), drumbeat::SchemaMismatch);
    CHECK(enc.next_sequence() == 0); // a refused message does not use a sequence number
}

TEST_CASE("Ledger rows round trip bit for bit", "[unit]") {
    std::vector<LedgerRecord> rows;
    for (int k = 0; k < 37; ++k) {
        const double x = 0.1 * k;
        rows.push_back({x, 1 + x, 2 + x, -3 - x, 4e-9 * x, 5 * x, 6 * x, 7 * x, 8 * x, -9.5 + x});
    }
    WireEncoder enc(kRun);
    for (const std::size_t n : {std::size_t{1}, rows.size()}) {
        const WireMessage m = enc.ledger(std::span(rows).first(n));
        REQUIRE(m.size() == 12);
        double kinetic1 = 0;
        if (n > 1) {
            std::memcpy(&kinetic1, m[3].data() + 8, 8); // column 1 = kinetic, row 1
            CHECK(kinetic1 == rows[1].kinetic);
        }
        const DecodedMessage out = WireDecoder().decode(m);
        const auto& back = std::get<LedgerMessage>(out.body).rows;
        REQUIRE(back.size() == n);
        CHECK(std::memcmp(back.data(), rows.data(), n * sizeof(LedgerRecord)) == 0);
    }
    CHECK_THROWS_AS(enc.ledger({}), drumbeat::SchemaMismatch);
}

TEST_CASE("Bye totals and hello meta round trip, sequence numbers count every message", "[unit]") {
    WireEncoder enc(kRun);
    const WireDecoder dec;
    const RunMeta meta = small_meta();
    const DecodedMessage hello = dec.decode(enc.hello(meta));
    CHECK(hello.header.sequence == 0);
    const RunMeta& got = std::get<HelloMessage>(hello.body).meta;
    CHECK(run_meta_to_json(got) == run_meta_to_json(meta));
    CHECK(got.particles.radius == meta.particles.radius);

    CHECK(dec.decode(enc.events(random_batch(10, false, 1))).header.sequence == 1);
    for (const bool complete : {true, false}) {
        StreamTotals t;
        t.complete = complete;
        t.reason = complete ? "" : std::string(3000, 'x') + " stability guard: overlap";
        t.end_time = 12.5;
        t.events = 123456789012ull;
        t.frames = 250;
        t.ledger_rows = 251;
        const DecodedMessage bye = dec.decode(enc.bye(t));
        CHECK(std::get<ByeMessage>(bye.body).totals == t);
        CHECK(bye.header.t_end == 12.5);
    }
    CHECK(enc.next_sequence() == 4);

    RunMeta other = meta;
    other.run_id = "ffffffffffffffffffffffffffffffff";
    CHECK_THROWS_WITH(enc.hello(other), Catch::Contains("run id"));
    other = meta;
    other.schema_version = 0;
    CHECK_THROWS_WITH(enc.hello(other), Catch::Contains("speaks version 1"));
    other = meta;
    other.scene_json = "\xff\xfe not UTF-8";
    CHECK_THROWS_WITH(enc.hello(other), Catch::Contains("cannot be written as JSON"));
    CHECK(enc.next_sequence() == 4);
}

TEST_CASE("Wire encode+decode throughput, 1,000-event batches", "[.slow]") {
    const EventBatch in = random_batch(1000, false, 5);
    WireEncoder enc(kRun);
    const WireDecoder dec;
    std::size_t events = 0;
    std::size_t bytes = 0;
    const auto start = std::chrono::steady_clock::now();
    double elapsed = 0;
    while (elapsed < 2.0) {
        for (int k = 0; k < 100; ++k) {
            const WireMessage m = enc.events(in);
            const DecodedMessage out = dec.decode(m);
            events += std::get<EventsMessage>(out.body).batch.size();
            for (const auto& p : m) {
                bytes += p.size();
            }
        }
        elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    const double rate = static_cast<double>(events) / elapsed;
    std::cout << "wire events encode+decode: " << rate / 1e6 << " M events/s ("
              << static_cast<double>(bytes) / static_cast<double>(events)
              << " B/event on the wire, " << static_cast<double>(bytes) / elapsed / 1e9
              << " GB/s)\n";
    CHECK(rate > 1e6);
}
