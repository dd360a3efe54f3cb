// Dynamic angle of repose on synthetic beds of known inclination: particles on a square lattice
// (pitch 6 mm, diameter 6 mm) filling the circular segment of a D = 0.4 m cross-section below a
// chord inclined by α at distance c from the axis, repeated along z (L = 0.1 m). Both estimators
// must recover α: the centroid one to 0.5° (the lattice only roughens the segment's edge), the
// surface fit to 1.5° (its points are the mean of the top three centres of 24 mm columns).
#include "drumbeat/analyzer/repose_angle.hpp"
#include "drumbeat/schema/error.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

using namespace drumbeat;
using namespace drumbeat::analyzer;

namespace {

constexpr double kD = 0.4;
constexpr double kL = 0.1;
constexpr double kPitch = 0.006;

struct Bed {
    schema::RunMeta meta = test::RunMetaBuilder()
                               .drum(kD, kL)
                               .species({{"abrasive", "abrasive", "glass", 0.006, 2500}})
                               .build();
    schema::Frame frame;
    void add(double x, double y, double z) {
        meta.particles.species.push_back(0);
        meta.particles.radius.push_back(0.003f);
        frame.position.insert(frame.position.end(), {static_cast<float>(x), static_cast<float>(y),
                                                     static_cast<float>(z)});
        frame.velocity.insert(frame.velocity.end(), {0.0f, 0.0f, 0.0f});
    }
};

/// The segment below the chord whose downward normal is (sin α, −cos α), at distance c (m).
Bed segment(double alpha_deg, double c) {
    Bed b;
    const double a = alpha_deg * std::numbers::pi / 180.0;
    const double nx = std::sin(a);
    const double ny = -std::cos(a);
    const double rmax = 0.5 * kD - 0.003;
    for (double z = 0.003; z < kL; z += kPitch) {
        for (double y = -rmax; y <= rmax; y += kPitch) {
            for (double x = -rmax; x <= rmax; x += kPitch) {
                if (std::hypot(x, y) <= rmax && x * nx + y * ny >= c) {
                    b.add(x, y, z);
                }
            }
        }
    }
    return b;
}

} // namespace

TEST_CASE("repose angle: both estimators recover the inclination of a segment bed", "[unit]") {
    for (const double alpha : {0.0, 30.0, 38.0, -25.0}) {
        for (const double c : {0.05, 0.09}) {
            const Bed bed = segment(alpha, c);
            const ParticleGroups groups(bed.meta);
            const ReposeAngleEstimator est(kD, kL, groups);
            const auto r = est.measure(bed.frame);
            INFO("alpha " << alpha << " c " << c << " particles " << r.particles << " columns "
                          << r.surface_columns);
            REQUIRE(r.centroid);
            REQUIRE(r.surface);
            CHECK(*r.centroid == Approx(alpha).margin(0.5));
            CHECK(*r.surface == Approx(alpha).margin(1.5));
            CHECK(r.surface_columns >= 5);
        }
    }
}

TEST_CASE("repose angle: end zones are ignored and a few flying particles barely matter",
          "[unit]") {
    Bed bed = segment(30.0, 0.07);
    const ParticleGroups clean_groups(bed.meta);
    const double clean = *ReposeAngleEstimator(kD, kL, clean_groups).measure(bed.frame).centroid;
    // A flat heap at the low end cap (z < 0.1 L) and ten particles in flight above the bed.
    for (double x = -0.15; x <= 0.15; x += kPitch) {
        bed.add(x, -0.17, 0.004);
    }
    for (int k = 0; k < 10; ++k) {
        bed.add(-0.05 + 0.01 * k, 0.05, 0.05);
    }
    const ParticleGroups groups(bed.meta);
    const auto r = ReposeAngleEstimator(kD, kL, groups).measure(bed.frame);
    REQUIRE(r.centroid);
    CHECK(*r.centroid == Approx(clean).margin(0.5));
    CHECK(*r.centroid == Approx(30.0).margin(0.8));
}

TEST_CASE("repose angle: bad options and empty frames", "[unit]") {
    const Bed bed = segment(30.0, 0.07);
    const ParticleGroups groups(bed.meta);
    ReposeOptions o;
    o.z_lo_fraction = 0.9;
    o.z_hi_fraction = 0.5;
    CHECK_THROWS_AS(ReposeAngleEstimator(kD, kL, groups, o), ConfigError);
    o = {};
    o.top = 0;
    CHECK_THROWS_AS(ReposeAngleEstimator(kD, kL, groups, o), ConfigError);
    // All particles outside the axial range: nothing to measure, no crash.
    o = {};
    o.z_lo_fraction = 0.995;
    o.z_hi_fraction = 1.0;
    const auto r = ReposeAngleEstimator(kD, kL, groups, o).measure(bed.frame);
    CHECK(r.particles == 0);
    CHECK(!r.centroid);
    CHECK(!r.surface);
    // A frame of the wrong size is refused.
    schema::Frame wrong;
    wrong.position = {0.0f, 0.0f, 0.0f};
    wrong.velocity = {0.0f, 0.0f, 0.0f};
    CHECK_THROWS_AS(ReposeAngleEstimator(kD, kL, groups).measure(wrong), SchemaMismatch);
    // A run of no particles: refused naming that, not a "--column-width" the user never gave
    // (its default, 2 x the largest diameter, is 0 there).
    const Bed empty;
    try {
        (void)ReposeAngleEstimator(kD, kL, ParticleGroups(empty.meta));
        FAIL("no exception");
    } catch (const ConfigError& e) {
        CHECK_THAT(e.what(), Catch::Matchers::Contains("no particles"));
    }
}
