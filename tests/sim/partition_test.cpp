// Partition (partition.hpp): who owns which pairs and particles. Expected bounds are counted by
// hand from the weights 1 + 14·[in contact].
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/partition.hpp"
#include "drumbeat/sim/thread_range.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

using namespace drumbeat::sim;
using drumbeat::ConfigError;

TEST_CASE("partition: equal shares split pairs by work and particles evenly", "[unit]") {
    Partition p;
    p.set_threads(2);
    SECTION("no contacts: half of the pairs each") {
        const std::vector<std::int32_t> none(30, -1);
        p.split(none, 10);
        CHECK(p.pair_begin(0) == 0);
        CHECK(p.pair_end(0) == 15);
        CHECK(p.pair_end(1) == 30);
        CHECK(p.particles(0, 10) == std::pair<std::size_t, std::size_t>{0, 5});
        CHECK(p.particles(1, 10) == std::pair<std::size_t, std::size_t>{5, 10});
    }
    SECTION("two touching pairs first weigh as much as the 28 others") {
        // Weights 15, 15, then 28 × 1: total 58; the cumulative weight reaches 29 at pair 1.
        std::vector<std::int32_t> slots(30, -1);
        slots[0] = 0;
        slots[1] = 1;
        p.split(slots, 10);
        CHECK(p.pair_end(0) == 2);
        CHECK(p.pair_begin(1) == 2);
        CHECK(p.pair_end(1) == 30);
    }
    SECTION("the particle split follows a change of the particle count") {
        p.split(std::vector<std::int32_t>(4, -1), 10);
        CHECK(p.particles(1, 7) == thread_range(7, 1, 2));
    }
}

TEST_CASE("partition: unequal shares", "[unit]") {
    Partition p;
    p.set_threads(2);
    const std::vector<double> shares = {3.0, 1.0};
    p.set_shares(shares);
    REQUIRE_FALSE(p.equal_shares());
    CHECK(p.shares()[0] == Approx(0.75).epsilon(1e-15));
    CHECK(p.shares()[1] == Approx(0.25).epsilon(1e-15));
    p.split(std::vector<std::int32_t>(40, -1), 8);
    CHECK(p.pair_end(0) == 30); // 3/4 of 40 pairs of weight 1
    CHECK(p.particles(0, 8) == std::pair<std::size_t, std::size_t>{0, 6});
    CHECK(p.particles(1, 8) == std::pair<std::size_t, std::size_t>{6, 8});
    SECTION("set_threads restores equal shares") {
        p.set_threads(2);
        CHECK(p.equal_shares());
        CHECK(p.shares()[0] == 0.5);
    }
    SECTION("rebalance moves work away from the slower thread") {
        const std::vector<double> busy = {1.0, 1.0 / 3.0}; // thread 1 is faster per share
        p.set_threads(2);
        p.rebalance(busy);
        const auto expected = rebalanced_shares(std::vector<double>{0.5, 0.5}, busy);
        CHECK(p.shares()[1] == Approx(expected[1]).epsilon(1e-15));
        CHECK(p.shares()[1] > 0.5);
    }
}

TEST_CASE("partition: bad thread counts and shares name the setting", "[unit]") {
    Partition p;
    CHECK_THROWS_AS(p.set_threads(0), ConfigError);
    p.set_threads(2);
    CHECK_THROWS_AS(p.set_shares(std::vector<double>{1.0}), ConfigError);
    CHECK_THROWS_AS(p.set_shares(std::vector<double>{1.0, -1.0}), ConfigError);
    CHECK_THROWS_AS(p.set_shares(std::vector<double>{1.0, std::nan("")}), ConfigError);
    CHECK_THROWS_AS(p.set_shares(std::vector<double>{1.0, std::numeric_limits<double>::infinity()}),
                    ConfigError);
    CHECK(p.equal_shares()); // a refused call changes nothing
}

TEST_CASE("partition: a range's reach holds every particle its pairs touch", "[unit]") {
    Partition p;
    p.set_threads(2);
    const std::vector<PairIJ> pairs = {{2, 5}, {1, 3}, {0, 9}, {4, 6}};
    p.split(std::vector<std::int32_t>(pairs.size(), -1), 10);
    REQUIRE(p.pair_end(0) == 2);
    p.find_reach(0, pairs, 10);
    p.find_reach(1, pairs, 10);
    CHECK(p.reach(0) == std::pair<std::size_t, std::size_t>{1, 6});
    CHECK(p.reach(1) == std::pair<std::size_t, std::size_t>{0, 10});
    SECTION("an empty range reaches nothing") {
        p.split(std::vector<std::int32_t>{}, 10);
        p.find_reach(1, std::vector<PairIJ>{}, 10);
        CHECK(p.reach(1).first == p.reach(1).second);
    }
}
