// The step on several OpenMP threads (force_account.hpp): reproducible for a fixed thread
// count, equal to the one-thread step to rounding, and a stability failure met by any thread
// reported like on one thread. (Ledger closure and sorting on 2 threads:
// drum_simulation_test.cpp.)
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/stability_error.hpp"
#include "small_drum.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

using namespace drumbeat;
using sim::Vec3;

namespace {

sim::SimulationOptions on_threads(int threads) {
    sim::SimulationOptions o;
    o.threads = threads;
    return o;
}

} // namespace

TEST_CASE("two threads: the same run twice is identical bit for bit", "[integration]") {
    const auto scene = test::small_drum_scene();
    const auto run = [&scene]() {
        sim::Simulation s(scene, on_threads(2));
        test::fill_lattice(s, scene);
        (void)s.settle(0.05, 1e-3);
        s.run(0.05);
        return std::make_pair(std::vector<Vec3>(s.positions().begin(), s.positions().end()),
                              s.dissipation().total());
    };
    const auto first = run();
    const auto second = run();
    CHECK(first.second == second.second);
    CHECK(first.first == second.first);
}

TEST_CASE("two threads reproduce the one-thread step to rounding", "[integration]") {
    // One settled, turning state; a copy continues on two threads. The pair forces are the same
    // numbers summed in another order, so over a few steps (too few for the flow's chaos to
    // amplify 1e-16 into anything visible) the states agree to ~1e-12.
    const auto scene = test::small_drum_scene();
    sim::Simulation one(scene, on_threads(1));
    test::fill_lattice(one, scene);
    (void)one.settle(0.1, 1e-3);
    one.run(0.03);
    REQUIRE(one.open_contacts() > one.size() / 2);
    sim::Simulation two = one;
    two.set_threads(2);
    REQUIRE(two.threads() == 2);
    for (int k = 0; k < 10; ++k) {
        one.step();
        two.step();
    }
    double dx = 0;
    double dv = 0;
    double v_max = 0;
    for (std::size_t i = 0; i < one.size(); ++i) {
        dx = std::max(dx, (one.positions()[i] - two.positions()[i]).norm());
        dv = std::max(dv, (one.velocities()[i] - two.velocities()[i]).norm());
        v_max = std::max(v_max, one.velocities()[i].norm());
    }
    INFO("max |dx| " << dx << " m, max |dv| " << dv << " m/s, max |v| " << v_max << " m/s");
    CHECK(dx < 1e-12);
    CHECK(dv < 1e-9 * v_max);
    CHECK(two.event_count() == one.event_count());
    CHECK(two.open_contacts() == one.open_contacts());
    CHECK(two.dissipation().total() == Approx(one.dissipation().total()).epsilon(1e-9));
    CHECK(two.drive_work() == Approx(one.drive_work()).epsilon(1e-9));
}

TEST_CASE("a stability failure met by the second thread stops the step", "[unit]") {
    // Twenty touching pairs along x; the last one overlaps by 6.7 % of the smaller radius and
    // lies in the second thread's range of the pair list.
    auto scene = test::free_space_scene();
    sim::Simulation s(scene, on_threads(2));
    for (int k = 0; k < 20; ++k) {
        const double x0 = 0.03 * k - 0.3;
        const double gap = k == 19 ? 0.0002 : 0.0;
        s.add_particle(0, Vec3(x0, 0, 0.5));
        s.add_particle(0, Vec3(x0 + 0.006 - gap, 0, 0.5));
    }
    try {
        s.step();
        FAIL("no StabilityError");
    } catch (const sim::StabilityError& e) {
        CHECK(e.failure() == sim::StabilityFailure::overlap);
        CHECK(e.particle_id() == 38);
        CHECK_THAT(e.what(), Catch::Contains("particles 38 and 39"));
    }
}
