// WallContactStore (wall_contact_store.hpp): records for open wall contacts alone, slots that
// move with the particles, the force loop's opened/closed lists settled after it.
#include "drumbeat/sim/wall_contact_store.hpp"

#include <catch2/catch.hpp>
#include <vector>

using namespace drumbeat::sim;

namespace {
TrackedWallContact open_record(double fn) {
    TrackedWallContact c;
    c.history.active = true;
    c.history.fn_elastic = fn;
    c.episode.add(fn, 0.0, 0.0, Vec3::Zero());
    return c;
}
} // namespace

TEST_CASE("wall contact store: records only for open contacts, slots reused", "[unit]") {
    WallContactStore s;
    s.reset(4);
    CHECK(s.size() == 4);
    CHECK(s.open_contacts() == 0);
    CHECK(s.pool_size() == 0);
    s.put(2, 0, open_record(1.0));
    s.put(2, 2, open_record(2.0));
    s.put(3, 1, open_record(4.0));
    CHECK(s.active[2] == 5);
    CHECK(s.active[3] == 2);
    CHECK(s.open_contacts() == 3);
    CHECK(s.pool_size() == 3);
    REQUIRE(s.find(2, 2) != nullptr);
    CHECK(s.find(2, 2)->history.fn_elastic == 2.0);
    CHECK(s.find(2, 1) == nullptr);
    s.put(2, 2, open_record(8.0)); // replaced in its slot
    CHECK(s.pool_size() == 3);
    CHECK(s.find(2, 2)->history.fn_elastic == 8.0);
    CHECK(s.open_energy() == 1.0 + 8.0 + 4.0);
    s.clear(2);
    CHECK(s.active[2] == 0);
    CHECK(s.find(2, 0) == nullptr);
    CHECK(s.open_contacts() == 1);
    CHECK(s.open_energy() == 4.0);
    s.put(0, 1, open_record(16.0)); // takes a released slot: the pool does not grow
    CHECK(s.pool_size() == 3);
    CHECK(s.open_contacts() == 2);
    CHECK(s.find(0, 1)->history.fn_elastic == 16.0);
}

TEST_CASE("wall contact store: the force loop's opened and closed contacts settled after it",
          "[unit]") {
    WallContactStore s;
    s.reset(3);
    s.put(1, 0, open_record(1.0));
    // A thread closes particle 1's cylinder contact and opens particle 0's high cap.
    const std::int32_t closed = s.slot(1, 0);
    REQUIRE(closed != WallContactStore::kNone);
    s.forget(1, 0);
    s.active[1] = 0;
    std::vector<std::int32_t> closed_slots{closed};
    std::vector<OpenedWall> opened{{0, 2, open_record(3.0)}};
    s.active[0] = 4;
    s.settle(opened, closed_slots);
    CHECK(opened.empty());
    CHECK(closed_slots.empty());
    CHECK(s.find(1, 0) == nullptr);
    REQUIRE(s.find(0, 2) != nullptr);
    CHECK(s.find(0, 2)->history.fn_elastic == 3.0);
    CHECK(s.open_contacts() == 1);
    CHECK(s.pool_size() == 1); // the closed one's slot was released before the new one took it
    // The episodes restart for open contacts (their energy since the restart is zero).
    s.restart_episodes(0.5);
    CHECK(s.find(0, 2)->episode.segment_start == 0.5);
    CHECK(s.open_energy() == 0.0);
}

TEST_CASE("wall contact store: slots and open bits follow a permutation", "[unit]") {
    WallContactStore s;
    s.reset(3);
    s.put(0, 1, open_record(5.0));
    s.put(2, 0, open_record(7.0));
    const std::vector<std::uint32_t> order = {2, 0, 1}; // new index k holds old order[k]
    s.permute(order, 2);
    CHECK(s.active == std::vector<std::uint8_t>{1, 2, 0});
    REQUIRE(s.find(0, 0) != nullptr);
    CHECK(s.find(0, 0)->history.fn_elastic == 7.0);
    REQUIRE(s.find(1, 1) != nullptr);
    CHECK(s.find(1, 1)->history.fn_elastic == 5.0);
    CHECK(s.find(2, 0) == nullptr);
    CHECK(s.find(2, 1) == nullptr);
    // The energy is added by particle then wall, in the new order: 7 then 5.
    CHECK(s.open_energy(0.25) == (0.25 + 7.0) + 5.0);
}

TEST_CASE("wall contact store: keep holds the records of its particles", "[unit]") {
    WallContactStore s;
    s.reset(4);
    s.put(1, 2, open_record(3.0));
    s.put(3, 0, open_record(6.0));
    const std::vector<std::uint32_t> keep = {1, 3}; // particles 0 and 2 hold no record
    s.keep(keep);
    REQUIRE(s.size() == 2);
    CHECK(s.active == std::vector<std::uint8_t>{4, 1});
    REQUIRE(s.find(0, 2) != nullptr);
    CHECK(s.find(0, 2)->history.fn_elastic == 3.0);
    REQUIRE(s.find(1, 0) != nullptr);
    CHECK(s.find(1, 0)->history.fn_elastic == 6.0);
    s.add_particle();
    CHECK(s.size() == 3);
    CHECK(s.active[2] == 0);
    CHECK(s.find(2, 0) == nullptr);
    CHECK(s.open_contacts() == 2);
}
