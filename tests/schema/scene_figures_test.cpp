// SceneFigures against the numbers of docs/PHYSICS.md §1 and §3 (computed there independently,
// printed to 3–4 significant figures: tolerance 0.5 % unless stated).
#include "drumbeat/schema/pair_table.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <string>

using drumbeat::schema::PairFigures;
using drumbeat::schema::Scene;
using drumbeat::schema::SceneFigures;
using drumbeat::schema::SceneLoader;

namespace {

constexpr double kTol = 5e-3;

Scene paper(const std::string& name, const std::vector<std::string>& overrides = {}) {
    return SceneLoader::load_file(drumbeat::test::source_dir() / "scenes" / (name + ".json"),
                                  overrides);
}

const PairFigures& pair_named(const SceneFigures& f, const std::string& name) {
    for (const auto& p : f.pairs()) {
        if (p.name == name) {
            return p;
        }
    }
    FAIL("no pair " << name);
    throw; // unreachable
}

} // namespace

TEST_CASE("Rayleigh time matches docs/PHYSICS.md §1 (R = 3 mm, rho 2500, nu 0.25)", "[unit]") {
    CHECK(SceneFigures::rayleigh_time(0.003, 2500, 22e9, 0.25) == Approx(3.46e-6).epsilon(kTol));
    CHECK(SceneFigures::rayleigh_time(0.003, 2500, 1e9, 0.25) == Approx(16.2e-6).epsilon(kTol));
    CHECK(SceneFigures::rayleigh_time(0.003, 2500, 1e8, 0.25) == Approx(51.4e-6).epsilon(kTol));
    CHECK(SceneFigures::rayleigh_time(0.003, 2500, 1e7, 0.25) == Approx(162e-6).epsilon(kTol));
}

TEST_CASE("Restitution beta matches docs/PHYSICS.md §8.1", "[unit]") {
    // printed to 4 decimals: absolute tolerance 6e-5
    CHECK(SceneFigures::beta(0.91) == Approx(-0.0300).margin(6e-5));
    CHECK(SceneFigures::beta(0.727) == Approx(-0.1010).margin(6e-5));
    CHECK(SceneFigures::beta(0.90) == Approx(-0.0335).margin(6e-5));
    CHECK(SceneFigures::beta(0.722) == Approx(-0.1031).margin(6e-5));
    CHECK(SceneFigures::beta(0.8185) == Approx(-0.0636).margin(6e-5));
    CHECK(SceneFigures::beta(1.0) == 0.0);
}

TEST_CASE("Paper counts and masses (F read as bulk bed, packing 0.60)", "[unit]") {
    for (const char* name : {"paper-F10-n40", "paper-F10-n80"}) {
        const SceneFigures f(paper(name));
        REQUIRE(f.species().size() == 2);
        CHECK(f.species()[0].count == 13333);
        CHECK(f.species()[1].count == 1667);
        CHECK(f.total_count() == 15000);
        CHECK(f.total_mass() == Approx(7.5).epsilon(0.01)); // printed as 7.5 kg
        CHECK(f.drum_volume() == Approx(0.05027).epsilon(1e-3));
    }
    for (const char* name : {"paper-F20-n40", "paper-F20-n80"}) {
        const SceneFigures f(paper(name));
        CHECK(f.species()[0].count == 26667);
        CHECK(f.species()[1].count == 3333);
        CHECK(f.total_mass() == Approx(15.1).epsilon(kTol));
    }
    const SceneFigures f(paper("paper-F10-n40"));
    CHECK(f.species()[0].mass == Approx(2.827e-4).epsilon(kTol));
    CHECK(f.species()[1].mass == Approx(2.262e-3).epsilon(kTol));
}

TEST_CASE("Hertz figures at true stiffness, 1 m/s (docs/PHYSICS.md §1, §3)", "[unit]") {
    // the paper scene with the stiffness scale removed
    const SceneFigures f(paper("paper-F10-n40", {"stiffness.shear_modulus=22e9"}), 1.0);
    CHECK(f.stiffness_scale() == Approx(1.0));
    CHECK(f.rayleigh_time() == Approx(3.46e-6).epsilon(kTol));
    CHECK(f.time_step() == Approx(0.866e-6).epsilon(kTol));
    CHECK(static_cast<double>(f.steps_for_duration()) == Approx(3.46e7).epsilon(kTol));
    struct Row {
        const char* pair;
        double overlap, tc, e_star, g_star, r_star, m_star;
    };
    const Row rows[] = {
        {"abrasive-abrasive", 6.71e-6, 19.7e-6, 29.33e9, 6.29e9, 1.5e-3, 1.41e-4},
        {"abrasive-media", 7.98e-6, 23.5e-6, 29.33e9, 6.29e9, 2.0e-3, 2.51e-4},
        {"media-media", 13.4e-6, 39.5e-6, 29.33e9, 6.29e9, 3.0e-3, 1.13e-3},
        {"abrasive-wall", 13.0e-6, 38.2e-6, 7.98e9, 1.59e9, 3.0e-3, 2.827e-4},
        {"media-wall", 26.0e-6, 76.4e-6, 7.98e9, 1.59e9, 6.0e-3, 2.262e-3},
    };
    REQUIRE(f.pairs().size() == 5);
    for (const auto& r : rows) {
        INFO(r.pair);
        const auto& p = pair_named(f, r.pair);
        CHECK(p.peak_overlap == Approx(r.overlap).epsilon(kTol));
        CHECK(p.contact_time == Approx(r.tc).epsilon(kTol));
        CHECK(p.e_star == Approx(r.e_star).epsilon(kTol));
        CHECK(p.g_star == Approx(r.g_star).epsilon(kTol));
        CHECK(p.r_star == Approx(r.r_star).epsilon(1e-9));
        CHECK(p.m_star == Approx(r.m_star).epsilon(kTol));
        // steps per contact from the t_c and dt of docs/PHYSICS.md §1 and §3
        CHECK(p.steps_per_contact == Approx(r.tc / 0.866e-6).epsilon(0.01));
    }
    // 6-6 peak force (4/3) E* sqrt(R*) delta^1.5 = 26.3 N (§3)
    const auto& p66 = pair_named(f, "abrasive-abrasive");
    CHECK(4.0 / 3.0 * p66.e_star * std::sqrt(p66.r_star) * std::pow(p66.peak_overlap, 1.5) ==
          Approx(26.3).epsilon(kTol));
    CHECK(p66.overlap_fraction == Approx(6.71e-6 / 3e-3).epsilon(kTol));
    CHECK(f.worst_pair().name == "abrasive-abrasive");
    CHECK(f.warnings().empty()); // 22.7 steps per contact, 0.2 % overlap
}

TEST_CASE("Softened paper scene: 100 MPa step, steps and the steps-per-contact warning", "[unit]") {
    // The 100 MPa row of the docs/PHYSICS.md §1 table (the paper scenes run at 3e8, docs/STUDY.md).
    const SceneFigures f(paper("paper-F10-n40", {"stiffness.shear_modulus=1e8"}));
    CHECK(f.true_shear_modulus() == 22e9);
    CHECK(f.used_shear_modulus() == Approx(1e8));
    CHECK(f.rayleigh_time() == Approx(51.4e-6).epsilon(kTol));
    CHECK(f.time_step() == Approx(12.8e-6).epsilon(kTol));
    CHECK(static_cast<double>(f.steps_for_duration()) == Approx(2.34e6).epsilon(kTol));
    CHECK(f.impact_speed() == 1.0); // shell speed 0.84 m/s < 1 m/s
    // t_c scales as E*^(-2/5): 19.7 us * 220^(2/5); dt as G^(-1/2)
    const double tc = 19.7e-6 * std::pow(220.0, 0.4);
    CHECK(f.worst_pair().name == "abrasive-abrasive");
    CHECK(f.worst_pair().steps_per_contact == Approx(tc / 12.84e-6).epsilon(0.01));
    REQUIRE(f.warnings().size() == 1); // only 6-6 is below 15 steps; overlaps are < 5 %
    CHECK_THAT(f.warnings()[0], Catch::Contains("abrasive-abrasive") && Catch::Contains("< 15"));
}

TEST_CASE("Drum figures: shell speed, Froude number, critical speed (docs/PHYSICS.md §1)",
          "[unit]") {
    const SceneFigures f40(paper("paper-F10-n40"));
    CHECK(f40.froude() == Approx(0.36).epsilon(0.01));
    CHECK(f40.critical_rpm() == Approx(67.9).epsilon(kTol));
    const SceneFigures f80(paper("paper-F20-n80"));
    CHECK(f80.froude() == Approx(1.43).epsilon(kTol));
    CHECK(f80.impact_speed() == Approx(1.68).epsilon(kTol)); // shell speed above 1 m/s
    const SceneFigures fv(paper("paper-F20-n80"), 2.0);
    CHECK(fv.impact_speed() == 2.0);
}

TEST_CASE("Too soft: 10 MPa at 2 m/s overlaps about 17 % of R* (docs/PHYSICS.md §1)", "[unit]") {
    const SceneFigures f(paper("paper-F10-n40", {"stiffness.shear_modulus=1e7"}), 2.0);
    const auto& p = pair_named(f, "abrasive-abrasive");
    CHECK(p.peak_overlap / p.r_star == Approx(0.17).epsilon(0.03)); // "≈ 17 %"
    bool overlap_warned = false;
    for (const auto& w : f.warnings()) {
        overlap_warned = overlap_warned || w.find("peak overlap") != std::string::npos;
    }
    CHECK(overlap_warned);
}

TEST_CASE("Explicit step, explicit particle counts and estimates", "[unit]") {
    const auto s = SceneLoader::load_file(
        drumbeat::test::source_dir() / "tests/scenes/two-sphere-impact.json", {"time.step=1e-6"});
    const SceneFigures f(s);
    CHECK(f.explicit_step());
    CHECK(f.time_step() == 1e-6);
    CHECK(f.steps_for_duration() == 200); // 0.2 ms / 1 us
    CHECK(f.total_count() == 2);
    CHECK(f.total_mass() ==
          Approx(2 * 2500 * std::numbers::pi * 0.006 * 0.006 * 0.006 / 6).epsilon(1e-12));
    CHECK(std::isnan(f.froude())); // g = 0
    // estimate: N * 3 contacts / segment interval
    CHECK(f.estimated_events_per_second() == Approx(2 * 3 / 0.01));
}
