// Malformed stream messages (wire_decoder.hpp): each defect is refused with SchemaMismatch and a
// message naming it. Defects behind the checksum are resealed (WireChecksum::seal) so that the
// decoder's later checks are reached; the byte positions come from docs/STREAM_PROTOCOL.md.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_checksum.hpp"
#include "drumbeat/schema/wire_decoder.hpp"
#include "drumbeat/schema/wire_encoder.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

using drumbeat::SchemaMismatch;
using namespace drumbeat::schema;

namespace {

const RunId kRun = RunId::from_hex("a0a1a2a3a4a5a6a7a8a9aaabacadaeaf");

EventBatch three_events() {
    EventBatch b;
    for (int k = 0; k < 3; ++k) {
        CollisionEvent e{};
        e.time = 1.0 + 0.25 * k;
        e.position[0] = 0.1f * static_cast<float>(k);
        e.energy_normal = 1e-4f;
        e.pair = 1;
        e.kind = EventKind::closed;
        b.events.push_back(e);
    }
    return b;
}

RunMeta meta() {
    return drumbeat::test::RunMetaBuilder()
        .current_schema()
        .run_id(kRun.to_hex())
        .species({{"media", "media", "steel", 0.01, 7800.0}})
        .particles({0, 0})
        .build();
}

template <class T>
void put(WirePart& part, std::size_t offset, T value) {
    std::memcpy(part.data() + offset, &value, sizeof(T));
}

WirePart text(const std::string& s) {
    WirePart p(s.size());
    std::memcpy(p.data(), s.data(), s.size());
    return p;
}

enum class Base { events, events_ids, frame, ledger, hello, bye };

WireMessage make(Base base) {
    WireEncoder enc(kRun, 7);
    switch (base) {
    case Base::events:
        return enc.events(three_events());
    case Base::events_ids: {
        EventBatch b = three_events();
        b.ids = {{1, 2}, {3, 4}, {5, kWallId}};
        return enc.events(b);
    }
    case Base::frame: {
        Frame f;
        f.time = 0.5;
        f.position = {1, 2, 3, 4, 5, 6};
        f.velocity = {0, 0, 0, 1, 1, 1};
        return enc.frame(f);
    }
    case Base::ledger: {
        const std::vector<LedgerRecord> rows = {{0.0, 1, 2, 3, 4, 5, 6, 7, 8, 9},
                                                {0.05, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
        return enc.ledger(rows);
    }
    case Base::hello:
        return enc.hello(meta());
    case Base::bye: {
        StreamTotals t;
        t.complete = true;
        t.reason = "complete";
        t.end_time = 2.0;
        return enc.bye(t);
    }
    }
    return {};
}

struct Case {
    const char* name;
    Base base;
    std::function<void(WireMessage&)> mutate;
    bool reseal; // recompute the checksum after mutating
    const char* expected;
    WireLimits limits = {};
};

} // namespace

TEST_CASE("Malformed messages are refused with SchemaMismatch naming the defect", "[unit]") {
    WireLimits unlimited;
    unlimited.max_events = std::numeric_limits<std::uint64_t>::max();
    const std::vector<Case> cases = {
        {"no parts", Base::events, [](WireMessage& m) { m.clear(); }, false, "0 parts"},
        {"type name only", Base::events, [](WireMessage& m) { m.resize(1); }, false, "1 parts"},
        {"17 parts", Base::events, [](WireMessage& m) { m.resize(17); }, false, "17 parts"},
        {"column missing", Base::events, [](WireMessage& m) { m.pop_back(); }, true,
         "9 parts; 10 expected"},
        {"ids flag without ids part", Base::events,
         [](WireMessage& m) { put<std::uint16_t>(m[1], 10, kWireFlagHasIds); }, true,
         "10 parts; 11 expected (with ids)"},
        {"unknown type name", Base::events, [](WireMessage& m) { m[0] = text("evnts"); }, false,
         "unknown type name 'evnts'"},
        {"binary type name", Base::events,
         [](WireMessage& m) { m[0] = text(std::string(3, '\0')); }, false,
         "unknown type name '\\x00"},
        {"unknown type code", Base::events, [](WireMessage& m) { put<std::uint16_t>(m[1], 8, 9); },
         false, "unknown type code 9"},
        {"name and code disagree", Base::events, [](WireMessage& m) { m[0] = text("frame"); },
         false, "disagrees with header type code 2"},
        {"bad magic", Base::events, [](WireMessage& m) { m[1][3] = std::byte{'X'}; }, false,
         "bad magic 'DRMX'"},
        {"schema version 3", Base::events, [](WireMessage& m) { put<std::uint32_t>(m[1], 4, 3); },
         false, "message schema version 3; this drumbeat speaks version 1"},
        {"header of 5 bytes", Base::events, [](WireMessage& m) { m[1].resize(5); }, false,
         "truncated header"},
        {"header of 40 bytes", Base::events, [](WireMessage& m) { m[1].resize(40); }, false,
         "truncated header"},
        {"header of 65 bytes", Base::events, [](WireMessage& m) { m[1].push_back(std::byte{0}); },
         false, "oversized header"},
        {"unknown flag", Base::frame, [](WireMessage& m) { put<std::uint16_t>(m[1], 10, 1); }, true,
         "unknown flags 0x0001"},
        {"checksum mismatch", Base::events, [](WireMessage& m) { m[5][2] ^= std::byte{0x10}; },
         false, "checksum mismatch"},
        {"header corrupted (sequence)", Base::events,
         [](WireMessage& m) { m[1][33] = std::byte{1}; }, false, "checksum mismatch"},
        {"pair column short", Base::events, [](WireMessage& m) { m[4].pop_back(); }, true,
         "column 'pair' holds 2 bytes"},
        {"ids column long", Base::events_ids, [](WireMessage& m) { m[10].resize(32); }, true,
         "column 'ids' holds 32 bytes"},
        {"count above limit", Base::events,
         [](WireMessage& m) { put<std::uint64_t>(m[1], 56, std::uint64_t{1} << 40); }, true,
         "above the limit"},
        {"count overflows size", Base::events,
         [](WireMessage& m) { put<std::uint64_t>(m[1], 56, std::uint64_t{1} << 62); }, true,
         "more than memory", unlimited},
        {"invalid kind", Base::events, [](WireMessage& m) { m[9][1] = std::byte{7}; }, true,
         "invalid kind 7"},
        {"NaN time", Base::events,
         [](WireMessage& m) { put<double>(m[2], 8, std::numeric_limits<double>::quiet_NaN()); },
         true, "NaN"},
        {"events out of order", Base::events, [](WireMessage& m) { put<double>(m[2], 16, 0.5); },
         true, "not in time order"},
        {"header range disagrees", Base::events, [](WireMessage& m) { put<double>(m[1], 48, 9.0); },
         true, "time range"},
        {"frame velocity short", Base::frame, [](WireMessage& m) { m[4].resize(12); }, true,
         "column 'velocity'"},
        {"frame NaN time", Base::frame,
         [](WireMessage& m) { put<double>(m[2], 0, std::numeric_limits<double>::infinity()); },
         true, "must be finite"},
        {"ledger count 0", Base::ledger, [](WireMessage& m) { put<std::uint64_t>(m[1], 56, 0); },
         true, "one or more"},
        {"ledger out of order", Base::ledger, [](WireMessage& m) { put<double>(m[2], 8, -1.0); },
         true, "not in time order"},
        {"hello JSON malformed", Base::hello, [](WireMessage& m) { m[2] = text("{\"run_id\": "); },
         true, "meta JSON: not valid JSON"},
        // Depth-limited before anything walks the document (100000 levels crashed the decoder's
        // error message with a stack overflow; a deep unknown key was accepted).
        {"hello JSON 100000 levels deep", Base::hello,
         [](WireMessage& m) { m[2] = text(std::string(100000, '[') + std::string(100000, ']')); },
         true, "meta JSON: JSON nested 100000 levels deep"},
        {"hello unknown key 65 levels deep", Base::hello,
         [](WireMessage& m) {
             std::string j = run_meta_to_json(meta()).dump();
             j.insert(1, "\"extra\": " + std::string(65, '[') + std::string(65, ']') + ", ");
             m[2] = text(j);
         },
         true, "allowed: at most 64 levels"},
        {"hello duplicate key", Base::hello,
         [](WireMessage& m) {
             std::string j = run_meta_to_json(meta()).dump();
             j.insert(1, "\"seed\": 7, ");
             m[2] = text(j);
         },
         true, "duplicate key \"seed\""},
        {"hello JSON not a RunMeta", Base::hello, [](WireMessage& m) { m[2] = text("[1, 2]"); },
         true, "expected an object"},
        {"hello meta missing key", Base::hello,
         [](WireMessage& m) {
             auto j = run_meta_to_json(meta());
             j.erase("particles");
             m[2] = text(j.dump());
         },
         true, "run meta /particles: missing key"},
        {"hello run id differs", Base::hello,
         [](WireMessage& m) {
             RunMeta other = meta();
             other.run_id = std::string(32, '0');
             m[2] = text(run_meta_to_json(other).dump());
         },
         true, "disagrees with the header's run id"},
        {"bye complete flag 2", Base::bye, [](WireMessage& m) { m[2][32] = std::byte{2}; }, true,
         "complete flag 2"},
        {"bye totals short", Base::bye, [](WireMessage& m) { m[2].resize(32); }, true,
         "column 'totals'"},
        {"bye count 2", Base::bye, [](WireMessage& m) { put<std::uint64_t>(m[1], 56, 2); }, true,
         "count 2"},
    };
    REQUIRE(cases.size() >= 15);
    for (const Case& c : cases) {
        INFO("case: " << c.name);
        WireMessage m = make(c.base);
        REQUIRE_NOTHROW(WireDecoder(c.limits).decode(m)); // the base message is valid
        c.mutate(m);
        if (c.reseal) {
            WireChecksum::seal(m);
        }
        const WireDecoder dec(c.limits);
        CHECK_THROWS_AS(dec.decode(m), SchemaMismatch);
        CHECK_THROWS_WITH(dec.decode(m), Catch::Contains(c.expected));
    }
}
