// The step on several OpenMP threads (force_account.hpp): reproducible for a fixed thread
// count, equal to the one-thread step to rounding, and a stability failure met by any thread
// reported like on one thread. (Ledger closure and sorting on 2 threads:
// drum_simulation_test.cpp.)
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/neighbour_list.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/stability_error.hpp"
#include "drumbeat/sim/thread_range.hpp"
#include "small_drum.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <omp.h>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

using namespace drumbeat;
using sim::Vec3;

namespace {

sim::SimulationOptions on_threads(int threads) {
    sim::SimulationOptions o;
    o.threads = threads;
    return o;
}

/// The small drum settled and turning for 0.03 s on one thread, most particles in contact: the
/// common start of the comparisons below.
sim::Simulation
turning_drum(drumbeat::schema::RollingModel rolling = drumbeat::schema::RollingModel::rvd) {
    auto scene = test::small_drum_scene();
    scene.contact.rolling = rolling;
    sim::Simulation s(scene, on_threads(1));
    test::fill_lattice(s, scene);
    (void)s.settle(0.1, 1e-3);
    s.run(0.03);
    REQUIRE(s.open_contacts() > s.size() / 2);
    return s;
}

/// max_i |a_i − b_i|.
double largest_difference(std::span<const Vec3> a, std::span<const Vec3> b) {
    double d = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        d = std::max(d, (a[i] - b[i]).norm());
    }
    return d;
}

/// max_i |a_i|.
double largest_norm(std::span<const Vec3> a) {
    double m = 0;
    for (const Vec3& v : a) {
        m = std::max(m, v.norm());
    }
    return m;
}

/// Steps both copies of one state 10 times and checks that they agree to rounding: positions to
/// 1e-12 m, velocities and spins to 1e-9 of the largest, the same events and open contacts, the
/// energies by mechanism to 1e-9.
void step_and_compare(sim::Simulation& one, sim::Simulation& two) {
    for (int k = 0; k < 10; ++k) {
        one.step();
        two.step();
    }
    const double dx = largest_difference(one.positions(), two.positions());
    const double dv = largest_difference(one.velocities(), two.velocities());
    const double dw = largest_difference(one.angular_velocities(), two.angular_velocities());
    const double v_max = largest_norm(one.velocities());
    const double w_max = largest_norm(one.angular_velocities());
    INFO("max |dx| " << dx << " m, max |dv| " << dv << " m/s, max |dw| " << dw << " rad/s");
    CHECK(dx < 1e-12);
    CHECK(dv < 1e-9 * v_max);
    CHECK(dw < 1e-9 * w_max);
    CHECK(two.event_count() == one.event_count());
    CHECK(two.open_contacts() == one.open_contacts());
    const auto& a = one.dissipation();
    const auto& b = two.dissipation();
    CHECK(b.normal == Approx(a.normal).epsilon(1e-9));
    CHECK(b.tangential == Approx(a.tangential).epsilon(1e-9));
    CHECK(b.rolling == Approx(a.rolling).epsilon(1e-9));
    CHECK(two.event_energy() == Approx(one.event_energy()).epsilon(1e-9));
    CHECK(two.drive_work() == Approx(one.drive_work()).epsilon(1e-9));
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
    sim::Simulation one = turning_drum();
    sim::Simulation two = one;
    two.set_threads(2);
    REQUIRE(two.threads() == 2);
    step_and_compare(one, two);
}

TEST_CASE("uneven thread shares reproduce the one-thread step to rounding", "[integration]") {
    // The split that balance_by_time chooses, imposed: 80 % of the pair weight and of the
    // particles to thread 0. Particle ranges that did not tile the particles would leave some
    // unkicked (errors of mm, not 1e-12 m).
    sim::Simulation one = turning_drum();
    sim::Simulation two = one;
    two.set_threads(2);
    const std::vector<double> shares = {0.8, 0.2};
    two.set_thread_shares(shares);
    REQUIRE(two.thread_shares()[0] == Approx(0.8));
    step_and_compare(one, two);
    CHECK_THROWS_AS(two.set_thread_shares(std::vector<double>{1.0}), ConfigError);
    CHECK_THROWS_AS(two.set_thread_shares(std::vector<double>{0.5, -0.5}), ConfigError);
    two.set_threads(2); // back to the fixed split
    CHECK(two.thread_shares()[0] == 0.5);
}

namespace {

/// The thread of a two-thread step that evaluates candidate pair (i, j) at the first step, found
/// independently of the engine: the pair's place in the neighbour list (sorted by (i, j),
/// neighbour_list.hpp) and the split of that list into equal halves (thread_range.hpp: with no
/// open contact yet every candidate weighs the same). −1 if (i, j) is not a candidate.
int first_step_thread_of_pair(std::span<const Vec3> x, std::span<const double> radius, double skin,
                              std::uint32_t i, std::uint32_t j) {
    sim::NeighbourList list(skin);
    list.build(x, radius);
    const auto pairs = list.pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        if (pairs[k].i == i && pairs[k].j == j) {
            for (int t = 0; t < 2; ++t) {
                const auto [begin, end] = sim::thread_range(pairs.size(), t, 2);
                if (k >= begin && k < end) {
                    return t;
                }
            }
        }
    }
    return -1;
}

} // namespace

TEST_CASE("a stability failure met by the second thread stops the step", "[unit]") {
    // Twenty touching pairs along x, 3 cm apart (each pair is its own only candidate); the pair
    // `bad` overlaps by 6.7 % of the smaller radius. The last pair lies in the second thread's
    // half of the pair list, the first one in the first thread's half: both must be reported
    // like on one thread.
    const int bad = GENERATE(19, 0);
    INFO("overlapping pair " << bad);
    auto scene = test::free_space_scene();
    sim::Simulation s(scene, on_threads(2));
    for (int k = 0; k < 20; ++k) {
        const double x0 = 0.03 * k - 0.3;
        const double gap = k == bad ? 0.0002 : 0.0;
        s.add_particle(0, Vec3(x0, 0, 0.5));
        s.add_particle(0, Vec3(x0 + 0.006 - gap, 0, 0.5));
    }
    const auto first = static_cast<std::uint32_t>(2 * bad);
    const std::vector<double> radius(s.size(), 0.003);
    // Any skin below the 2.4 cm gap between pairs gives the engine's list of 20 candidates.
    const int thread = first_step_thread_of_pair(s.positions(), radius, 0.001, first, first + 1);
    CHECK(thread == (bad == 19 ? 1 : 0));
    try {
        s.step();
        FAIL("no StabilityError");
    } catch (const sim::StabilityError& e) {
        CHECK(e.failure() == sim::StabilityFailure::overlap);
        CHECK(e.particle_id() == first);
        CHECK_THAT(e.what(), Catch::Contains("particles " + std::to_string(first) + " and " +
                                             std::to_string(first + 1)));
    }
    CHECK(s.candidate_pairs() == 20); // the list the split above was computed for
    CHECK(s.neighbour_builds() == 1);
}

TEST_CASE("the batched pair loop reproduces the one-by-one loop to rounding", "[integration]") {
    // As above: one settled, turning state continued with the touching pairs evaluated in SIMD
    // lanes (contact_batch.hpp) and one by one (contact_model.hpp), on one and on two threads,
    // with rvd and with constant-torque rolling (whose batch path differs most from rvd's).
    using drumbeat::schema::RollingModel;
    const auto rolling = GENERATE(RollingModel::rvd, RollingModel::constant_torque);
    const sim::Simulation batched = turning_drum(rolling);
    for (const int threads : {1, 2}) {
        sim::Simulation a = batched;
        sim::Simulation b = batched;
        a.set_threads(threads);
        b.set_threads(threads);
        b.set_pair_batches(false);
        INFO(threads << " threads, rolling model " << static_cast<int>(rolling));
        step_and_compare(a, b);
    }
}

TEST_CASE("a step of two threads gets two threads even with dynamic adjustment on", "[unit]") {
    // OMP_DYNAMIC=true lets OpenMP start fewer threads than asked (by the load average): the
    // second thread's share of the pairs and particles would then go undone. The step switches
    // dynamic adjustment off for its caller (omp_team.hpp), so the run equals the reference.
    const auto scene = test::small_drum_scene();
    const auto run = [&scene](bool dynamic) {
        sim::Simulation s(scene, on_threads(2));
        test::fill_lattice(s, scene);
        omp_set_dynamic(dynamic ? 1 : 0);
        (void)s.settle(0.02, 1e-3);
        omp_set_dynamic(0);
        return std::vector<Vec3>(s.positions().begin(), s.positions().end());
    };
    CHECK(run(true) == run(false));
}

TEST_CASE("a step of two threads inside a parallel region that may not nest is refused", "[unit]") {
    // Called from an active parallel region with nesting off, the step's regions would run on
    // one thread and skip the second thread's share: a wrong answer. It throws instead.
    const auto scene = test::small_drum_scene();
    sim::Simulation s(scene, on_threads(2));
    test::fill_lattice(s, scene);
    const int levels = omp_get_max_active_levels();
    omp_set_max_active_levels(1);
    bool threw = false;
    std::string message;
#pragma omp parallel num_threads(2)
    {
#pragma omp single
        {
            try {
                s.step();
            } catch (const std::logic_error& e) {
                threw = true;
                message = e.what();
            }
        }
    }
    omp_set_max_active_levels(levels);
    CHECK(threw);
    CHECK_THAT(message, Catch::Contains("may not nest"));
    CHECK_NOTHROW(s.step()); // outside the region the same simulation steps on two threads
}
