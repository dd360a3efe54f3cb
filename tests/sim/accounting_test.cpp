// The accounting parts: StabilityGuard (stability_guard.hpp) and EnergyLedger
// (energy_ledger.hpp). Expected values are computed here from their formulas.
#include "drumbeat/sim/energy_ledger.hpp"
#include "drumbeat/sim/stability_guard.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using namespace drumbeat::sim;
using Catch::Matchers::Contains;

namespace {
ParticleState two_particles() {
    ParticleState p;
    p.add(0, 0.001, 1.0, Vec3(0, 0, 0.05), Vec3(1, 0, 0), Vec3::Zero());
    p.add(0, 0.001, 1.0, Vec3(0.01, 0, 0.05), Vec3::Zero(), Vec3::Zero());
    return p;
}
} // namespace

TEST_CASE("stability guard: the kinetic-energy bound is factor x E_ref", "[unit]") {
    const DrumWalls walls(0.1, 0.1);
    StabilityGuard guard(0.05, 10.0, false, walls);
    const ParticleState p = two_particles();
    guard.set_reference(p, Vec3(0, -9.81, 0), 0.1, 10.0);
    // M = 2 kg, |g| D = 0.981, shell speed ω D/2 = 0.5 m/s, initial kinetic ½ · 1 · 1² = 0.5 J.
    const double e_ref = 2.0 * (0.981 + 0.5 * 0.25) + 0.5;
    CHECK(guard.energy_limit() == Approx(10.0 * e_ref).epsilon(1e-14));
    const StepClock clock{0.25, 100, 1e-5};
    CHECK_NOTHROW(guard.check(p, 0.99 * guard.energy_limit(), clock));
    try {
        guard.check(p, 1.01 * guard.energy_limit(), clock);
        FAIL("no StabilityError");
    } catch (const StabilityError& e) {
        CHECK(e.failure() == StabilityFailure::runaway_energy);
        CHECK(e.particle_id() == 0); // the fastest
        CHECK(e.step() == 100);
        CHECK_THAT(e.what(), Contains("t = 0.25 s") && Contains("/time/step_fraction"));
    }
}

TEST_CASE("stability guard: non-finite and escaped particles are named", "[unit]") {
    const DrumWalls walls(0.1, 0.1);
    const StabilityGuard guard(0.05, 10.0, true, walls);
    ParticleState p = two_particles();
    p.id[1] = 7;
    SECTION("escaped") {
        p.x[1] = Vec3(0.06, 0, 0.05); // radius 0.05
        try {
            guard.check(p, 0.0, {});
            FAIL("no StabilityError");
        } catch (const StabilityError& e) {
            CHECK(e.failure() == StabilityFailure::escaped);
            CHECK(e.particle_id() == 7);
            // time.step is explicit: the advice names it instead of step_fraction
            CHECK_THAT(e.what(), Contains("/time/step (set explicitly in this scene)"));
            CHECK_THAT(e.what(), !Contains("step_fraction"));
        }
    }
    SECTION("non-finite") {
        p.w[1] = Vec3(std::nan(""), 0, 0);
        try {
            guard.check(p, 0.0, {});
            FAIL("no StabilityError");
        } catch (const StabilityError& e) {
            CHECK(e.failure() == StabilityFailure::non_finite);
            CHECK(e.particle_id() == 7);
        }
    }
}

TEST_CASE("stability guard: the overlap message names both bodies", "[unit]") {
    const StabilityGuard guard(0.05, 10.0, false, DrumWalls(0.1, 0.1));
    try {
        guard.fail_overlap({3, 4}, 1e-4, 1e-3, {});
    } catch (const StabilityError& e) {
        CHECK(e.failure() == StabilityFailure::overlap);
        CHECK_THAT(e.what(), Contains("particles 3 and 4") && Contains("10.00 % of the smaller") &&
                                 Contains("limit 5.00 %"));
    }
    try {
        guard.fail_overlap({3, drumbeat::schema::kWallId}, 1e-4, 1e-3, {});
    } catch (const StabilityError& e) {
        CHECK_THAT(e.what(), Contains("particle 3 with the drum wall") && Contains("its radius"));
    }
}

TEST_CASE("energy ledger: a row from the particles and the sums", "[unit]") {
    ParticleState p;
    const double r = 0.002;
    p.add(0, r, 2.0, Vec3(0, 0.1, 0), Vec3(1, 2, 2), Vec3(0, 0, 3));
    EnergyLedger ledger;
    ledger.drive_work = 1.5;
    ledger.dissipated.normal = 0.25;
    const auto row = ledger.record(p, Vec3(0, -9.81, 0), 0.5);
    CHECK(row.time == 0.5);
    CHECK(row.kinetic == Approx(0.5 * 2.0 * 9.0).epsilon(1e-15));
    CHECK(row.rotational == Approx(0.5 * 0.4 * 2.0 * r * r * 9.0).epsilon(1e-12));
    CHECK(row.gravitational == Approx(2.0 * 9.81 * 0.1).epsilon(1e-15));
    CHECK(row.drive_work == 1.5);
    CHECK(row.dissipated_normal == 0.25);
    ledger.restart();
    CHECK(ledger.drive_work == 0.0);
    CHECK(ledger.dissipated.total() == 0.0);
}

TEST_CASE("energy ledger: merge adds the threads' sums in order and then rethrows", "[unit]") {
    std::vector<ForceAccount> accounts(2);
    accounts[0].dissipated.tangential = 1.0;
    accounts[0].elastic = 2.0;
    accounts[1].dissipated.tangential = 0.5;
    accounts[1].elastic = 3.0;
    accounts[1].drive_work = 4.0;
    accounts[1].events.push_back({drumbeat::schema::CollisionEvent{}, {1, 2}, 0.125});
    EventCollector events;
    EnergyLedger ledger;
    ledger.elastic = 100.0; // of the previous sample: replaced, not added
    ledger.merge(accounts, events);
    CHECK(ledger.dissipated.tangential == 1.5);
    CHECK(ledger.elastic == 5.0);
    CHECK(ledger.drive_work == 4.0);
    CHECK(events.count() == 1);
    CHECK(events.total_energy() == 0.125);
    CHECK(accounts[1].events.empty());
    SECTION("a thread's failure is rethrown after the sums, its buffers cleared") {
        accounts[1].own_force.assign(3, Vec3::Ones());
        accounts[1].failure = std::make_exception_ptr(std::runtime_error("thread 1"));
        CHECK_THROWS_WITH(ledger.merge(accounts, events), "thread 1");
        CHECK(ledger.dissipated.tangential == 3.0); // 1.5 again
        CHECK(accounts[1].own_force.empty());
    }
}
