// Deterministic fuzzing of the wire decoder: valid messages of every type, truncated, bit-flipped,
// with parts dropped, duplicated or inserted — resealed half of the time so the checks behind the
// checksum are reached. The decoder must return or throw SchemaMismatch, nothing else (no other
// exception, no crash; build with -fsanitize=address,undefined to check for UB).
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_checksum.hpp"
#include "drumbeat/schema/wire_decoder.hpp"
#include "drumbeat/schema/wire_encoder.hpp"

#include <catch2/catch.hpp>
#include <exception>
#include <random>
#include <string>

using namespace drumbeat::schema;

namespace {

std::vector<WireMessage> corpus() {
    const RunId run = RunId::from_hex("0f0e0d0c0b0a09080706050403020100");
    WireEncoder enc(run);
    std::vector<WireMessage> out;
    RunMeta meta;
    meta.schema_version = kSchemaVersion;
    meta.run_id = run.to_hex();
    meta.scene_json = R"({"name":"fuzz"})";
    meta.species = {{"a", "media", "m", 0.01, 1000.0}, {"b", "abrasive", "m", 0.005, 1000.0}};
    meta.pairs = PairTable({"a", "b"});
    meta.particles.species = {0, 1, 1};
    meta.particles.radius = {0.005f, 0.0025f, 0.0025f};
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

} // namespace

TEST_CASE("Wire decoder survives 20,000 mutated messages", "[unit]") {
    const std::vector<WireMessage> base = corpus();
    const WireDecoder dec;
    for (const WireMessage& m : base) {
        REQUIRE_NOTHROW(dec.decode(m));
    }
    std::mt19937 rng(20240611u);
    int accepted = 0;
    int refused = 0;
    int resealed = 0;
    for (int iteration = 0; iteration < 20'000; ++iteration) {
        WireMessage m = base[static_cast<std::size_t>(rng() % base.size())];
        for (unsigned k = 0, n = 1 + rng() % 3; k < n; ++k) {
            mutate(m, rng);
        }
        if (rng() % 2 && m.size() >= 2 && m[1].size() == kWireHeaderSize) {
            WireChecksum::seal(m);
            ++resealed;
        }
        try {
            (void)dec.decode(m);
            ++accepted;
        } catch (const drumbeat::SchemaMismatch&) {
            ++refused;
        } catch (const std::exception& e) {
            FAIL("iteration " << iteration << ": unexpected exception: " << e.what());
        } catch (...) {
            FAIL("iteration " << iteration << ": unexpected non-standard exception");
        }
    }
    INFO("accepted " << accepted << ", refused " << refused << ", resealed " << resealed);
    CHECK(accepted + refused == 20'000);
    CHECK(refused > 10'000); // most mutations must be caught
    CHECK(accepted > 100);   // resealed value flips (energies, positions) decode fine
}
