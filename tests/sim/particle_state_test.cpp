// ParticleState (particle_state.hpp) and Integrator (integrator.hpp): the arrays declared once,
// their reordering, and velocity Verlet against the analytic free fall.
#include "drumbeat/sim/drum_walls.hpp"
#include "drumbeat/sim/integrator.hpp"
#include "drumbeat/sim/particle_state.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

using namespace drumbeat::sim;

TEST_CASE("particle state: add sets the derived quantities of a solid sphere", "[unit]") {
    ParticleState p;
    CHECK(std::isinf(p.min_radius()));
    CHECK(p.add(1, 0.002, 3e-4, Vec3(0.01, 0, 0.02), Vec3(1, 0, 0), Vec3(0, 0, 5)) == 0);
    CHECK(p.add(0, 0.001, 1e-4, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()) == 1);
    REQUIRE(p.size() == 2);
    CHECK(p.inv_mass[0] == Approx(1.0 / 3e-4).epsilon(1e-15));
    CHECK(p.inv_inertia[0] == Approx(1.0 / (0.4 * 3e-4 * 0.002 * 0.002)).epsilon(1e-15));
    CHECK(p.id[1] == 1);
    CHECK(p.species[0] == 1);
    CHECK(p.f[0] == Vec3::Zero());
    CHECK(p.min_radius() == 0.001);
}

TEST_CASE("particle state: permute moves every array with its particle", "[unit]") {
    for (const int threads : {1, 2}) {
        ParticleState p;
        for (int i = 0; i < 5; ++i) {
            const double k = i + 1.0;
            p.add(static_cast<std::uint8_t>(i), 1e-3 * k, 1e-4 * k, Vec3(k, 0, 0), Vec3(0, k, 0),
                  Vec3(0, 0, k));
            p.f[static_cast<std::size_t>(i)] = Vec3(2 * k, 0, 0);
            p.t[static_cast<std::size_t>(i)] = Vec3(0, 2 * k, 0);
        }
        const std::vector<std::uint32_t> order = {3, 0, 4, 1, 2};
        p.permute(order, threads);
        for (std::size_t k = 0; k < order.size(); ++k) {
            const double was = order[k] + 1.0;
            CHECK(p.id[k] == order[k]);
            CHECK(p.species[k] == order[k]);
            CHECK(p.x[k].x() == was);
            CHECK(p.v[k].y() == was);
            CHECK(p.w[k].z() == was);
            CHECK(p.f[k].x() == 2 * was);
            CHECK(p.t[k].y() == 2 * was);
            CHECK(p.radius[k] == 1e-3 * was);
            CHECK(p.mass[k] == 1e-4 * was);
            CHECK(p.inv_mass[k] == 1.0 / (1e-4 * was));
        }
    }
}

TEST_CASE("particle state: keep cuts to its particles in order, append adds by id", "[unit]") {
    ParticleState p;
    for (int i = 0; i < 6; ++i) {
        const double k = i + 1.0;
        p.add(static_cast<std::uint8_t>(i), 1e-3 * k, 1e-4 * k, Vec3(k, 0, 0), Vec3(0, k, 0),
              Vec3(0, 0, k));
        p.t[static_cast<std::size_t>(i)] = Vec3(0, 2 * k, 0);
    }
    const std::vector<std::uint32_t> keep = {1, 2, 4};
    p.keep(keep);
    REQUIRE(p.size() == 3);
    for (std::size_t k = 0; k < keep.size(); ++k) {
        const double was = keep[k] + 1.0;
        CHECK(p.id[k] == keep[k]);
        CHECK(p.species[k] == keep[k]);
        CHECK(p.x[k].x() == was);
        CHECK(p.v[k].y() == was);
        CHECK(p.w[k].z() == was);
        CHECK(p.t[k].y() == 2 * was);
        CHECK(p.radius[k] == 1e-3 * was);
        CHECK(p.inv_mass[k] == 1.0 / (1e-4 * was));
    }
    CHECK(p.inv_inertia.size() == 3);
    CHECK(p.append(41, 2, 0.006, 7e-3, 1.0 / 7e-3, 5.0) == 3);
    REQUIRE(p.size() == 4);
    CHECK(p.id[3] == 41);
    CHECK(p.species[3] == 2);
    CHECK(p.radius[3] == 0.006);
    CHECK(p.inv_inertia[3] == 5.0);
    CHECK(p.x[3] == Vec3::Zero());
    CHECK(p.f[3] == Vec3::Zero());
}

TEST_CASE("integrator: velocity Verlet follows a free fall exactly", "[unit]") {
    // Under a constant force velocity Verlet is exact: x_n = x_0 + v_0 t + ½ g t², v_n = v_0 + g t.
    ParticleState p;
    const Vec3 g(0, -9.81, 0);
    const DrumWalls walls(1.0, 1.0);
    p.add(0, 0.001, 1e-5, Vec3(0, 0.3, 0.5), Vec3(0.2, 1.0, 0), Vec3::Zero());
    Integrator::reset_forces(p, g, 1);
    const double dt = 1e-4;
    const int n = 1000;
    double kinetic = 0;
    for (int s = 0; s < n; ++s) {
        const Vec3 x_build = p.x[0];
        CHECK_FALSE(Integrator::kick_drift(p, 0, 1, dt, g, &x_build, 1.0));
        CHECK(p.f[0] == Vec3(p.mass[0] * g)); // restarted from gravity
        CHECK_FALSE(Integrator::second_kick(p, walls, 0, 1, dt, kinetic));
    }
    const double t = n * dt;
    const Vec3 x = Vec3(0, 0.3, 0.5) + t * Vec3(0.2, 1.0, 0) + 0.5 * t * t * g;
    CHECK(p.x[0].x() == Approx(x.x()).epsilon(1e-12));
    CHECK(p.x[0].y() == Approx(x.y()).epsilon(1e-12));
    CHECK(p.v[0].y() == Approx(1.0 + g.y() * t).margin(1e-12)); // 1 − 0.981: absolute
}

TEST_CASE("integrator: second kick sums the kinetic energy once", "[unit]") {
    ParticleState p;
    const DrumWalls walls(1.0, 1.0);
    const double r = 0.002;
    const double m = 3e-4;
    p.add(0, r, m, Vec3(0, 0, 0.5), Vec3(1, 2, 2), Vec3(0, 0, 10));
    p.add(0, r, m, Vec3(0, 0, 0.5), Vec3(0, 0, 1), Vec3::Zero());
    double kinetic = 0;
    CHECK_FALSE(Integrator::second_kick(p, walls, 0, 2, 1e-4, kinetic)); // F = T = 0
    // ½ m |v|² + ½ (2/5) m r² |ω|², computed here independently.
    const double expected = 0.5 * m * 9.0 + 0.5 * 0.4 * m * r * r * 100.0 + 0.5 * m * 1.0;
    CHECK(kinetic == Approx(expected).epsilon(1e-14));
    SECTION("a centre outside the drum is reported") {
        p.x[1] = Vec3(0.6, 0, 0.5);
        CHECK(Integrator::second_kick(p, walls, 0, 2, 1e-4, kinetic));
        CHECK_FALSE(Integrator::second_kick(p, walls, 0, 1, 1e-4, kinetic)); // not in range
    }
    SECTION("a drift beyond the skin limit marks the list stale") {
        const std::vector<Vec3> x_build = {p.x[0], p.x[1]};
        // particle 0 moves |v| dt = 3e-4 m; the limit is 1e-4 m
        CHECK(Integrator::kick_drift(p, 0, 2, 1e-4, Vec3::Zero(), x_build.data(), 1e-8));
    }
}
