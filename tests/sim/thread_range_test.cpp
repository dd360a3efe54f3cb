// The work split of the threaded step (thread_range.hpp): fixed ranges, and the shares that
// SimulationOptions::balance_by_time derives from the threads' measured times.
#include "drumbeat/sim/thread_range.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

using namespace drumbeat::sim;

TEST_CASE("rebalanced shares equalise the threads' times", "[unit]") {
    const std::vector<double> equal = {0.5, 0.5};
    SECTION("a thread twice as slow gets a third of the work at full damping") {
        // Speeds 0.5/1 and 0.5/2: the shares that equalise the times are 2/3 and 1/3.
        const auto s = rebalanced_shares(equal, std::vector<double>{1.0, 2.0}, 1.0);
        CHECK(s[0] == Approx(2.0 / 3.0).epsilon(1e-12));
        CHECK(s[1] == Approx(1.0 / 3.0).epsilon(1e-12));
    }
    SECTION("half of the way at the default damping") {
        const auto s = rebalanced_shares(equal, std::vector<double>{1.0, 2.0});
        CHECK(s[0] == Approx(0.5 + 0.5 * (2.0 / 3.0 - 0.5)).epsilon(1e-12));
        CHECK(s[0] + s[1] == Approx(1.0).epsilon(1e-15));
    }
    SECTION("equal times leave uneven shares alone (the balanced state)") {
        const std::vector<double> uneven = {0.7, 0.2, 0.1};
        const auto s = rebalanced_shares(uneven, std::vector<double>{0.3, 0.3, 0.3});
        for (std::size_t t = 0; t < uneven.size(); ++t) {
            CHECK(s[t] == Approx(uneven[t]).epsilon(1e-12));
        }
    }
    SECTION("times in proportion to the shares (equal speeds) move towards equal shares") {
        const auto s =
            rebalanced_shares(std::vector<double>{0.7, 0.3}, std::vector<double>{0.7, 0.3}, 1.0);
        CHECK(s[0] == Approx(0.5).epsilon(1e-12));
    }
    SECTION("a stalled thread keeps floor / n of the work before normalisation") {
        // Target (1 − 1e-6, 1e-6): thread 1 raised to 0.125, then both divided by ~1.125.
        const auto s = rebalanced_shares(equal, std::vector<double>{1.0, 1e6}, 1.0, 0.25);
        CHECK(s[1] == Approx(0.125 / (1.0 - 1e-6 + 0.125)).epsilon(1e-9));
        CHECK(s[0] + s[1] == Approx(1.0).epsilon(1e-15));
    }
    SECTION("no timing, no change") {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        CHECK(rebalanced_shares(equal, std::vector<double>{0.0, 1.0}) == equal);
        CHECK(rebalanced_shares(equal, std::vector<double>{nan, 1.0}) == equal);
        CHECK(rebalanced_shares(equal, std::vector<double>{1.0}) == equal);
    }
}

TEST_CASE("share bounds tile the items in order", "[unit]") {
    CHECK(share_bounds(10, std::vector<double>{0.5, 0.5}) == std::vector<std::size_t>{0, 5, 10});
    CHECK(share_bounds(10, std::vector<double>{0.2, 0.8}) == std::vector<std::size_t>{0, 2, 10});
    CHECK(share_bounds(7, std::vector<double>{1.0}) == std::vector<std::size_t>{0, 7});
    const auto b = share_bounds(1001, std::vector<double>{0.3, 0.3, 0.4});
    REQUIRE(b.size() == 4);
    CHECK(b.front() == 0);
    CHECK(b.back() == 1001);
    CHECK(b[1] == 300);
    CHECK(b[2] == 601); // llround(0.6 · 1001) = llround(600.6)
    // Equal shares give the fixed split's boundaries where count · t / n is whole.
    const auto [lo, hi] = thread_range(1000, 1, 2);
    CHECK(share_bounds(1000, std::vector<double>{0.5, 0.5})[1] == lo);
    CHECK(hi == 1000);
}
