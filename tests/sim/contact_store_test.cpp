// ContactStore (contact_store.hpp): the tables of open pair contacts through packing, a
// neighbour rebuild and a relabelling, and the per-particle wall records.
#include "drumbeat/sim/contact_store.hpp"

#include <catch2/catch.hpp>
#include <vector>

using namespace drumbeat::sim;

namespace {
TrackedContact open_contact(double fn) {
    TrackedContact c;
    c.history.active = true;
    c.history.fn_elastic = fn;
    return c;
}
} // namespace

TEST_CASE("contact table: a released slot is reused, zeroed", "[unit]") {
    ContactTable t;
    CHECK(t.acquire() == 0);
    CHECK(t.acquire() == 1);
    t.records[0].history.active = true;
    t.release(0);
    CHECK(t.acquire() == 0);
    CHECK_FALSE(t.records[0].history.active);
    CHECK(t.acquire() == 2);
}

TEST_CASE("contact store: pack puts each owner's records in pair order", "[unit]") {
    for (const int threads : {1, 2}) {
        Partition part;
        part.set_threads(threads);
        ContactStore s;
        std::vector<TrackedContact> records = {open_contact(1.0), open_contact(4.0)};
        std::vector<TrackedContact*> source(6, nullptr);
        source[1] = &records[0];
        source[4] = &records[1];
        const std::vector<PairIJ> pairs = {{0, 1}, {0, 2}, {1, 2}, {1, 3}, {2, 3}, {3, 4}};
        s.pack(source, part, pairs, 5);
        REQUIRE(s.tables.size() == static_cast<std::size_t>(threads));
        CHECK(s.slot[0] == -1);
        CHECK(s.slot[1] >= 0);
        CHECK(s.slot[4] >= 0);
        REQUIRE(s.pair_record(1, part) != nullptr);
        CHECK(s.pair_record(1, part)->history.fn_elastic == 1.0);
        CHECK(s.pair_record(4, part)->history.fn_elastic == 4.0);
        CHECK(s.pair_record(2, part) == nullptr);
        CHECK(s.open_contacts() == 2);
        SECTION("repack for another thread count keeps every record") {
            part.set_threads(3 - threads);
            s.repack(part, pairs, 5);
            CHECK(s.tables.size() == static_cast<std::size_t>(3 - threads));
            CHECK(s.pair_record(1, part)->history.fn_elastic == 1.0);
            CHECK(s.pair_record(4, part)->history.fn_elastic == 4.0);
        }
        SECTION("a rebuild carries the records by previous index, and hands back the rest") {
            s.set_aside(part);
            // New list: pair 0 was old pair 4, pair 2 old pair 0 (no record); old 1 not kept.
            const std::vector<std::int32_t> prev = {4, -1, 0};
            const auto left = s.carry(prev);
            REQUIRE(left.size() == 6);
            CHECK(left[1] != nullptr); // not carried: the caller closes it
            CHECK(left[1]->history.fn_elastic == 1.0);
            CHECK(left[4] == nullptr); // carried
            const std::vector<PairIJ> rebuilt = {{2, 3}, {0, 4}, {0, 1}};
            s.pack(s.source(), part, rebuilt, 5);
            CHECK(s.pair_record(0, part)->history.fn_elastic == 4.0);
            CHECK(s.pair_record(1, part) == nullptr);
            CHECK(s.pair_record(2, part) == nullptr);
            CHECK(s.open_contacts() == 1);
        }
    }
}

TEST_CASE("contact store: a relabelled pair in the other order swaps bodies 1 and 2", "[unit]") {
    Partition part;
    part.set_threads(1);
    ContactStore s;
    TrackedContact c = open_contact(2.0);
    c.history.tangential = Vec3(1, 2, 3);
    c.history.normal = Vec3(0, 0, 1);
    c.history.ft = Vec3(4, 5, 6);
    c.history.roll_1 = Vec3(7, 0, 0);
    c.history.roll_2 = Vec3(0, 8, 0);
    TrackedContact kept = c;
    std::vector<TrackedContact*> source = {&c, &kept};
    const std::vector<PairIJ> pairs = {{0, 1}, {2, 3}};
    s.pack(source, part, pairs, 4);
    const std::vector<std::uint32_t> relabel = {1, 0, 2, 3}; // 0 ↔ 1: pair 0 reverses
    s.flip_relabelled(relabel, pairs, part);
    const ContactHistory& h = s.pair_record(0, part)->history;
    CHECK(h.tangential == Vec3(-1, -2, -3));
    CHECK(h.normal == Vec3(0, 0, -1));
    CHECK(h.ft == Vec3(-4, -5, -6));
    CHECK(h.roll_1 == Vec3(0, 8, 0));
    CHECK(h.roll_2 == Vec3(7, 0, 0));
    CHECK(h.fn_elastic == 2.0);                                         // scalars stay
    CHECK(s.pair_record(1, part)->history.tangential == Vec3(1, 2, 3)); // order kept
}

TEST_CASE("contact store: wall records move with their particles", "[unit]") {
    ContactStore s;
    for (int i = 0; i < 3; ++i) {
        s.add_particle();
    }
    TrackedWallContact c;
    c.history.active = true;
    c.history.fn_elastic = 5.0;
    c.episode.add(1.0, 0.5, 0.25, Vec3::Zero());
    s.walls.put(0, 1, c);
    CHECK(s.walls.active[0] == 2);
    const std::vector<std::uint32_t> order = {2, 0, 1}; // new index k holds old order[k]
    s.permute_walls(order, 2);
    REQUIRE(s.walls.find(1, 1) != nullptr);
    CHECK(s.walls.find(1, 1)->history.fn_elastic == 5.0);
    CHECK(s.walls.find(0, 1) == nullptr);
    CHECK(s.walls.find(1, 0) == nullptr);
    CHECK(s.walls.active[1] == 2);
    CHECK(s.walls.active[0] == 0);
    CHECK(s.open_contacts() == 1);
    CHECK(s.open_energy() == Approx(1.75).epsilon(1e-15));
    s.restart_episodes(0.0);
    CHECK(s.open_energy() == 0.0);
}
