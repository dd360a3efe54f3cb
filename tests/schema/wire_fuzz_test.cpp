// Deterministic fuzzing of the wire decoder, from a fixed-seed corpus of valid messages of every
// type (hello, events with and without ids, empty events, frames, ledger, bye):
//   - byte level: truncated, bit-flipped, parts dropped, duplicated or inserted, header bytes
//     overwritten — resealed half of the time so the checks behind the checksum are reached;
//   - JSON level: the hello's meta JSON mutated by FuzzMutator (deep nesting up to 100000
//     levels, huge numbers, duplicate keys, wrong types, dropped and spliced values) and the
//     bye's reason text mutated, always resealed.
// The decoder must return or throw SchemaMismatch, nothing else (no other exception, no crash,
// no decode slower than a second; build with -fsanitize=address,undefined to check for UB).
// CI runs a few seconds' worth; DRUMBEAT_FUZZ_ITERATIONS=N sets the count of each test for a
// longer campaign: DRUMBEAT_FUZZ_ITERATIONS=1000000 build/bin/drumbeat_schema_tests "[fuzz]".
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_checksum.hpp"
#include "drumbeat/schema/wire_decoder.hpp"
#include "drumbeat/schema/wire_encoder.hpp"
#include "fuzz_mutator.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <exception>
#include <random>
#include <string>

using namespace drumbeat::schema;

namespace {

std::vector<WireMessage> corpus() {
    const RunId run = RunId::from_hex("0f0e0d0c0b0a09080706050403020100");
    WireEncoder enc(run);
    std::vector<WireMessage> out;
    const RunMeta meta =
        drumbeat::test::RunMetaBuilder()
            .current_schema()
            .run_id(run.to_hex())
            .scene_json(R"({"name":"fuzz"})")
            .species({{"a", "media", "m", 0.01, 1000.0}, {"b", "abrasive", "m", 0.005, 1000.0}})
            .particles({0, 1, 1})
            .build();
    out.push_back(enc.hello(meta));
    for (const bool ids : {false, true}) {
        EventBatch b;
        for (int k = 0; k < 20; ++k) {
            CollisionEvent e{};
            e.time = 0.01 * k;
            e.position[1] = static_cast<float>(k);
            e.energy_normal = 1e-3f;
            e.pair = static_cast<std::uint8_t>(k % 5);
            e.kind = k % 2 ? EventKind::segment : EventKind::closed;
            b.events.push_back(e);
            if (ids) {
                b.ids.push_back({static_cast<std::uint32_t>(k), kWallId});
            }
        }
        out.push_back(enc.events(b));
    }
    out.push_back(enc.events(EventBatch{}));
    Frame f;
    f.time = 0.25;
    f.position = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    f.velocity = {9, 8, 7, 6, 5, 4, 3, 2, 1};
    out.push_back(enc.frame(f));
    out.push_back(enc.frame(Frame{}));
    out.push_back(enc.ledger(std::vector<LedgerRecord>{{0.0, 1, 2, 3, 4, 5, 6, 7, 8, 9},
                                                       {0.05, 1, 2, 3, 4, 5, 6, 7, 8, 9}}));
    StreamTotals t;
    t.complete = true;
    t.reason = "complete";
    t.end_time = 1.0;
    t.events = 40;
    out.push_back(enc.bye(t));
    return out;
}

void mutate(WireMessage& m, std::mt19937& rng) {
    auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };
    switch (rng() % 6) {
    case 0: // truncate a part
        if (!m.empty()) {
            WirePart& p = m[pick(m.size())];
            p.resize(p.empty() ? 0 : pick(p.size()));
        }
        break;
    case 1: // flip 1..4 random bits
    case 2:
        for (std::size_t k = 0, n = 1 + pick(4); k < n && !m.empty(); ++k) {
            WirePart& p = m[pick(m.size())];
            if (!p.empty()) {
                p[pick(p.size())] ^= static_cast<std::byte>(1u << pick(8));
            }
        }
        break;
    case 3: // drop a part
        if (!m.empty()) {
            m.erase(m.begin() + static_cast<std::ptrdiff_t>(pick(m.size())));
        }
        break;
    case 4: // duplicate a part
        if (!m.empty()) {
            const std::size_t k = pick(m.size());
            m.insert(m.begin() + static_cast<std::ptrdiff_t>(pick(m.size() + 1)), WirePart(m[k]));
        }
        break;
    default: { // overwrite a random header field byte with a random value, or grow a part
        if (m.size() > 1 && !m[1].empty() && rng() % 2) {
            m[1][pick(m[1].size())] = static_cast<std::byte>(rng());
        } else if (!m.empty()) {
            WirePart& p = m[pick(m.size())];
            p.resize(p.size() + 1 + pick(16), static_cast<std::byte>(rng()));
        }
    }
    }
}

/// Decodes `m`: true if accepted, false if refused with SchemaMismatch; FAILs on anything else
/// and on a decode slower than a second (a hang).
bool decode_or_refuse(const WireDecoder& dec, const WireMessage& m, std::size_t iteration) {
    const auto t0 = std::chrono::steady_clock::now();
    bool accepted = false;
    try {
        (void)dec.decode(m);
        accepted = true;
    } catch (const drumbeat::SchemaMismatch&) {
        accepted = false;
    } catch (const std::exception& e) {
        FAIL("iteration " << iteration << ": unexpected exception: " << e.what());
    } catch (...) {
        FAIL("iteration " << iteration << ": unexpected non-standard exception");
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > 1.0) {
        FAIL("iteration " << iteration << ": decode took " << s << " s");
    }
    return accepted;
}

WirePart bytes_of(const std::string& s) {
    const auto* b = reinterpret_cast<const std::byte*>(s.data());
    return {b, b + s.size()};
}

std::string text_of(const WirePart& p) {
    return {reinterpret_cast<const char*>(p.data()), p.size()};
}

} // namespace

TEST_CASE("Wire decoder survives mutated messages of every type", "[unit][fuzz]") {
    const std::vector<WireMessage> base = corpus();
    const WireDecoder dec;
    for (const WireMessage& m : base) {
        REQUIRE_NOTHROW(dec.decode(m));
    }
    const std::size_t n = drumbeat::test::fuzz_iterations(20'000);
    std::mt19937 rng(20240611u);
    std::size_t accepted = 0;
    std::size_t refused = 0;
    std::size_t resealed = 0;
    for (std::size_t iteration = 0; iteration < n; ++iteration) {
        WireMessage m = base[static_cast<std::size_t>(rng() % base.size())];
        for (unsigned k = 0, rounds = 1 + rng() % 3; k < rounds; ++k) {
            mutate(m, rng);
        }
        if (rng() % 2 && m.size() >= 2 && m[1].size() == kWireHeaderSize) {
            WireChecksum::seal(m);
            ++resealed;
        }
        ++(decode_or_refuse(dec, m, iteration) ? accepted : refused);
    }
    INFO("accepted " << accepted << ", refused " << refused << ", resealed " << resealed);
    CHECK(accepted + refused == n);
    CHECK(refused > n / 2);    // most mutations must be caught
    CHECK(accepted > n / 200); // resealed value flips (energies, positions) decode fine
}

TEST_CASE("Wire decoder survives hellos with mutated meta JSON and byes with mutated reasons",
          "[unit][fuzz]") {
    const std::vector<WireMessage> base = corpus();
    const WireMessage& hello = base.front();
    const WireMessage& bye = base.back();
    REQUIRE(hello[0] == bytes_of("hello"));
    REQUIRE(bye[0] == bytes_of("bye"));
    const WireDecoder dec;
    drumbeat::test::FuzzMutator mutator(20261218u);
    const std::size_t n = drumbeat::test::fuzz_iterations(4'000);
    std::size_t accepted = 0;
    std::size_t refused = 0;
    for (std::size_t iteration = 0; iteration < n; ++iteration) {
        WireMessage m = iteration % 8 == 7 ? bye : hello;
        WirePart& text = m[m[0] == bytes_of("bye") ? 3 : 2];
        text = bytes_of(mutator.mutate(text_of(text)));
        WireChecksum::seal(m); // always: the JSON checks lie behind the checksum
        ++(decode_or_refuse(dec, m, iteration) ? accepted : refused);
    }
    INFO("accepted " << accepted << ", refused " << refused << " of " << n);
    CHECK(accepted + refused == n);
    CHECK(refused > n / 4);   // most mutated metas are not valid RunMetas
    CHECK(accepted > n / 20); // byes with any reason text, metas with a harmless change
}
