// A sphere on the flat low end cap (z = 0) of a wide drum at rest, gravity along −z: the cap is
// exactly flat, so the plane results of docs/PHYSICS.md §2.4 and §3 apply without a curvature
// correction (the inner cylinder would be concave, 1/R* = 1/R − 1/R_drum).
#include "drumbeat/sim/simulation.hpp"
#include "scene_builders.hpp"
#include "validation_log.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>

using namespace drumbeat;
using sim::Vec3;

namespace {

constexpr double kG = 9.81;

/// Static overlap on the cap, computed here: δ_s = (3mg / (4E*√R))^(2/3).
double resting_overlap(double diameter) {
    const double e_star = 1.0 / test::inverse_e_star(test::kGlassShear, test::kGlassPoisson,
                                                     test::kAcrylicShear, test::kAcrylicPoisson);
    const double m = test::sphere_mass(diameter);
    return std::pow(3.0 * m * kG / (4.0 * e_star * std::sqrt(0.5 * diameter)), 2.0 / 3.0);
}

} // namespace

TEST_CASE("resting overlap of a sphere on a wall", "[validation]") {
    auto scene = test::floor_scene();
    test::set_interaction(scene, 1, schema::kWallSpecies, 0.3, 0.5, 0.0);
    sim::Simulation s(scene);
    const double r = 0.006;
    s.add_particle(1, Vec3(0, 0, r));
    s.run(0.003);
    const double delta = r - s.positions()[0].z();
    INFO("overlap " << delta << " m vs " << resting_overlap(0.012) << " m");
    test::report_validation(
        {"resting overlap of a 12 mm glass sphere on the acrylic end cap",
         "δ_s = (3 m g / (4 E* √R))^(2/3) = " + test::json_number(resting_overlap(0.012)) + " m",
         "0.5 %", delta, "m"});
    CHECK(delta == Approx(resting_overlap(0.012)).epsilon(0.005));
    CHECK(std::abs(s.velocities()[0].z()) < 1e-6);
}

TEST_CASE("a sphere launched sliding on a wall rolls at 5/7 v0", "[validation]") {
    auto scene = test::floor_scene();
    const double mu = 0.5;
    test::set_interaction(scene, 0, schema::kWallSpecies, 0.5, mu, 0.0);
    sim::Simulation s(scene);
    const double r = 0.003;
    const double v0 = 0.5;
    s.add_particle(0, Vec3(0, 0, r - resting_overlap(0.006)), Vec3(v0, 0, 0));
    const double t_roll = 2.0 * v0 / (7.0 * mu * kG); // end of sliding
    s.run(0.5 * t_roll);
    const double v_half = s.velocities()[0].x();
    s.run(t_roll);
    const auto v = s.velocities()[0];
    const auto w = s.angular_velocities()[0];
    const double slip = (v + w.cross(Vec3(0, 0, -r))).norm();
    INFO("v at t_roll/2 " << v_half << ", final " << v.x() << " (5/7 v0 = " << 5.0 / 7.0 * v0
                          << "), slip " << slip);
    test::report_validation(
        {"6 mm sphere launched sliding without spin at v0 = 0.5 m/s on the "
         "end cap (μ = 0.5): speed at half the sliding time",
         "v0 − μ g t_roll/2 = " + test::json_number(v0 - mu * kG * 0.5 * t_roll) + " m/s", "1 %",
         v_half, "m/s"});
    test::report_validation({"same sphere: speed once rolling",
                             "5/7 v0 = " + test::json_number(5.0 / 7.0 * v0) + " m/s", "1 %", v.x(),
                             "m/s"});
    test::report_validation({"same sphere: slip speed once rolling", "0",
                             "1e-3 v0 = " + test::json_number(1e-3 * v0) + " m/s", slip, "m/s"});
    CHECK(v_half == Approx(v0 - mu * kG * 0.5 * t_roll).epsilon(0.01));
    CHECK(v.x() == Approx(5.0 / 7.0 * v0).epsilon(0.01));
    CHECK(slip < 1e-3 * v0);
}

TEST_CASE("rolling friction decelerates a rolling sphere at (5/7) mu_r g", "[validation]") {
    using schema::RollingModel;
    for (const auto model : {RollingModel::constant_torque, RollingModel::rvd}) {
        auto scene = test::floor_scene();
        scene.contact.rolling = model;
        const double mu_r = 0.05;
        test::set_interaction(scene, 0, schema::kWallSpecies, 0.5, 0.5, mu_r);
        sim::Simulation s(scene);
        const double r = 0.003;
        const double v0 = 0.5;
        s.add_particle(0, Vec3(0, 0, r - resting_overlap(0.006)), Vec3(v0, 0, 0),
                       Vec3(0, v0 / r, 0));
        s.run(0.05);
        const double t1 = s.time();
        const double v1 = s.velocities()[0].x();
        s.run(0.3);
        const double a = (v1 - s.velocities()[0].x()) / (s.time() - t1);
        const double expected = 5.0 / 7.0 * mu_r * kG;
        INFO("model " << static_cast<int>(model) << ": deceleration " << a << " vs " << expected);
        test::report_validation(
            {std::string("rolling deceleration of a 6 mm sphere on the end cap (μ_r = 0.05), ") +
                 (model == RollingModel::rvd ? "RVD model" : "constant-torque model"),
             "a = (5/7) μ_r g = " + test::json_number(expected) + " m/s²", "1 %", a, "m/s²"});
        CHECK(a == Approx(expected).epsilon(0.01));
        // Stopping distance v0²/(2a) is the consequence; the dissipation is rolling work.
        CHECK(s.dissipation().rolling > 0.0);
    }
}
