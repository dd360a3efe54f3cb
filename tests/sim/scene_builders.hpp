#pragma once
/// Scenes built in code for the sim tests (the JSON loader is tested elsewhere): the paper's
/// materials (docs/PHYSICS.md §1) — glass beads of 6 mm ("abrasive", species 0) and 12 mm ("media",
/// species 1), acrylic drum — with helpers to change one interaction or the stiffness.
#include "drumbeat/schema/pair_table.hpp"
#include "drumbeat/schema/scene.hpp"

#include <cmath>
#include <numbers>

namespace drumbeat::test {

inline constexpr double kGlassDensity = 2500.0;
inline constexpr double kGlassShear = 22e9;
inline constexpr double kGlassPoisson = 0.25;
inline constexpr double kAcrylicShear = 3e9;
inline constexpr double kAcrylicPoisson = 0.35;

inline void set_interaction(schema::Scene& s, int a, int b, double e, double mu_s, double mu_r) {
    for (auto& it : s.interactions) {
        if ((it.first == a && it.second == b) || (it.first == b && it.second == a)) {
            it.restitution = e;
            it.static_friction = mu_s;
            it.rolling_friction = mu_r;
            return;
        }
    }
    s.interactions.push_back({a, b, e, mu_s, mu_r});
}

/// The paper's two species and interactions (docs/PHYSICS.md §1, §8 item 1) in a drum of the given
/// size and speed; gravity (0, −9.81, 0); true stiffness unless `shear_modulus` > 0.
inline schema::Scene paper_scene(double diameter = 0.4, double length = 0.4, double rpm = 0.0,
                                 double shear_modulus = 0.0) {
    schema::Scene s;
    s.name = "test";
    s.seed = 7;
    s.drum = {diameter, length, rpm, 1};
    s.materials = {{"glass", kGlassDensity, kGlassShear, kGlassPoisson},
                   {"acrylic", 1250.0, kAcrylicShear, kAcrylicPoisson}};
    s.species = {{"abrasive", 0.006, 0, "abrasive"}, {"media", 0.012, 0, "media"}};
    set_interaction(s, 0, 0, 0.91, 0.435, 0.01);
    set_interaction(s, 0, 1, 0.8185, 0.435, 0.01);
    set_interaction(s, 1, 1, 0.727, 0.435, 0.01);
    set_interaction(s, 0, schema::kWallSpecies, 0.90, 0.50, 0.055);
    set_interaction(s, 1, schema::kWallSpecies, 0.722, 0.50, 0.055);
    if (shear_modulus > 0.0) {
        s.stiffness.shear_modulus = shear_modulus;
        s.stiffness.material = 0;
    }
    s.output.frame_interval = 0.01;
    s.output.segment_interval = 0.01;
    return s;
}

/// Free space for binary impacts: a 1 m drum at rest, no gravity.
inline schema::Scene free_space_scene(double shear_modulus = 0.0) {
    auto s = paper_scene(1.0, 1.0, 0.0, shear_modulus);
    s.gravity = {0.0, 0.0, 0.0};
    return s;
}

/// A flat floor: the low end cap (z = 0) of a wide drum at rest, gravity along −z.
inline schema::Scene floor_scene(double shear_modulus = 0.0) {
    auto s = paper_scene(2.0, 1.0, 0.0, shear_modulus);
    s.gravity = {0.0, 0.0, -9.81};
    return s;
}

inline double sphere_mass(double diameter) {
    return kGlassDensity * std::numbers::pi / 6.0 * diameter * diameter * diameter;
}

/// 1/E* of two materials from G and ν, computed here independently of the engine.
inline double inverse_e_star(double g1, double nu1, double g2, double nu2) {
    return (1.0 - nu1 * nu1) / (2.0 * g1 * (1.0 + nu1)) +
           (1.0 - nu2 * nu2) / (2.0 * g2 * (1.0 + nu2));
}

} // namespace drumbeat::test
