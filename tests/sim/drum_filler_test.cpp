// Drum filling: geometry, overlaps, counts, reproducibility, mixing (docs/DESIGN.md §4 "Filling").
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/drum_filler.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

using drumbeat::sim::DrumFiller;
using drumbeat::sim::FillOptions;
using drumbeat::sim::Placement;

namespace {

// A few thousand spheres, 6/12 mm at equal volume shares (as in the paper), 14 % solid.
constexpr double kD = 0.2;
constexpr double kL = 0.1;
const std::vector<double> kDiameters = {0.006, 0.012};
const std::vector<std::size_t> kCounts = {2000, 250};

} // namespace

TEST_CASE("DrumFiller places every sphere inside the drum without overlap", "[unit]") {
    const auto out = DrumFiller{}.fill(kD, kL, kDiameters, kCounts, 7);
    REQUIRE(out.size() == 2250);
    const double c = 0.02 * 0.012; // default clearance: 2 % of the larger diameter
    std::vector<std::size_t> per_species(2, 0);
    for (const auto& p : out) {
        REQUIRE((p.species == 0 || p.species == 1));
        ++per_species[static_cast<std::size_t>(p.species)];
        const double r = 0.5 * kDiameters[static_cast<std::size_t>(p.species)];
        const double radial = std::hypot(p.position.x(), p.position.y());
        CHECK(radial + r + c <= 0.5 * kD + 1e-12);
        CHECK(p.position.z() - r - c >= -1e-12);
        CHECK(p.position.z() + r + c <= kL + 1e-12);
    }
    CHECK(per_species == kCounts);
    // Larger spheres first (insertion order is the output order).
    CHECK(std::all_of(out.begin(), out.begin() + 250,
                      [](const Placement& p) { return p.species == 1; }));
    // Brute force over all pairs: gap >= clearance (1e-12 m for rounding).
    std::size_t violations = 0;
    for (std::size_t a = 0; a < out.size(); ++a) {
        for (std::size_t b = a + 1; b < out.size(); ++b) {
            const double need = 0.5 * (kDiameters[static_cast<std::size_t>(out[a].species)] +
                                       kDiameters[static_cast<std::size_t>(out[b].species)]) +
                                c;
            if ((out[a].position - out[b].position).norm() < need - 1e-12) {
                ++violations;
            }
        }
    }
    CHECK(violations == 0);
    // The fall height is limited: the region (3× the solid volume, 43 % of the drum's cross
    // section) lies below y ≈ −0.09 R; allow for the region being raised a little.
    double y_max = -1.0;
    for (const auto& p : out) {
        y_max = std::max(y_max, p.position.y());
    }
    CHECK(y_max < 0.2 * 0.5 * kD);
}

TEST_CASE("DrumFiller is reproducible from the seed", "[unit]") {
    const DrumFiller filler;
    const auto a = filler.fill(kD, kL, kDiameters, kCounts, 99);
    const auto b = filler.fill(kD, kL, kDiameters, kCounts, 99);
    const auto c = filler.fill(kD, kL, kDiameters, kCounts, 100);
    REQUIRE(a.size() == b.size());
    bool same = true;
    for (std::size_t k = 0; k < a.size(); ++k) {
        same = same && a[k].species == b[k].species && a[k].position == b[k].position;
    }
    CHECK(same);
    std::size_t differing = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
        differing += a[k].position != c[k].position ? 1U : 0U;
    }
    CHECK(differing == a.size());
}

TEST_CASE("DrumFiller mixes the species well", "[unit]") {
    // Media (12 mm) number fraction 1/9 overall; in each axial half and each lateral half it
    // must be within 0.03 (the binomial σ is ~0.007 for ~1,100 spheres per half).
    const auto out = DrumFiller{}.fill(kD, kL, kDiameters, kCounts, 3);
    const double overall = 250.0 / 2250.0;
    auto fraction = [&](auto in_half) {
        double media = 0;
        double all = 0;
        for (const auto& p : out) {
            if (in_half(p.position)) {
                all += 1;
                media += p.species == 1 ? 1 : 0;
            }
        }
        return media / all;
    };
    CHECK(std::abs(fraction([](const Eigen::Vector3d& x) { return x.z() < 0.5 * kL; }) - overall) <
          0.03);
    CHECK(std::abs(fraction([](const Eigen::Vector3d& x) { return x.z() >= 0.5 * kL; }) - overall) <
          0.03);
    CHECK(std::abs(fraction([](const Eigen::Vector3d& x) { return x.x() < 0.0; }) - overall) <
          0.03);
    CHECK(std::abs(fraction([](const Eigen::Vector3d& x) { return x.x() >= 0.0; }) - overall) <
          0.03);
}

TEST_CASE("DrumFiller interleaves species of equal diameter", "[unit]") {
    const auto out = DrumFiller{}.fill(0.1, 0.05, {0.006, 0.006}, {300, 300}, 5);
    REQUIRE(out.size() == 600);
    std::size_t first_half_species1 = 0;
    for (std::size_t k = 0; k < 300; ++k) {
        first_half_species1 += out[k].species == 1 ? 1U : 0U;
    }
    CHECK(first_half_species1 > 100); // shuffled, not 300 of one then 300 of the other
    CHECK(first_half_species1 < 200);
}

TEST_CASE("DrumFiller segment geometry matches the analytic area", "[unit]") {
    const double R = 0.2;
    CHECK(DrumFiller::segment_area(R, -R) == Approx(0.0).margin(1e-15));
    CHECK(DrumFiller::segment_area(R, 0.0) == Approx(0.5 * std::numbers::pi * R * R));
    CHECK(DrumFiller::segment_area(R, R) == Approx(std::numbers::pi * R * R));
    // Below h = −R/2: the segment of half-angle 60°, area R²(θ − sin θ cos θ) with θ = π/3.
    const double theta = std::numbers::pi / 3.0;
    const double area = R * R * (theta - std::sin(theta) * std::cos(theta));
    CHECK(DrumFiller::segment_area(R, -0.5 * R) == Approx(area).epsilon(1e-12));
    CHECK(DrumFiller::segment_height(R, area) == Approx(-0.5 * R).epsilon(1e-9));
    CHECK(DrumFiller::segment_height(R, 10.0) == R);
}

TEST_CASE("DrumFiller rejects impossible fills with ConfigError", "[unit]") {
    const DrumFiller filler;
    try { // solid volume above half the drum: refused at once
        (void)filler.fill(0.05, 0.05, {0.006}, {600}, 1);
        FAIL("expected ConfigError");
    } catch (const drumbeat::ConfigError& e) {
        CHECK(e.pointer() == "/composition/fill_fraction");
        CHECK_THAT(e.what(), Catch::Contains("placed 0 of 600"));
    }
    // ~45 % solid: random insertion jams; bounded attempts keep the test fast.
    FillOptions few;
    few.attempts_per_sphere = 200;
    few.attempts_at_full_drum = 2000;
    try {
        (void)DrumFiller(few).fill(0.05, 0.05, {0.006}, {390}, 1);
        FAIL("expected ConfigError");
    } catch (const drumbeat::ConfigError& e) {
        CHECK(e.pointer() == "/composition/fill_fraction");
        CHECK_THAT(e.what(), Catch::Contains("placed") && Catch::Contains("of 390"));
    }
    CHECK_THROWS_AS(filler.fill(0.05, 0.05, {0.06}, {1}, 1), drumbeat::ConfigError);
    CHECK_THROWS_AS(filler.fill(-1.0, 0.05, {0.006}, {1}, 1), drumbeat::ConfigError);
    CHECK_THROWS_AS(filler.fill(0.05, 0.0, {0.006}, {1}, 1), drumbeat::ConfigError);
    CHECK_THROWS_AS(filler.fill(0.05, 0.05, {0.006, 0.003}, {1}, 1), drumbeat::ConfigError);
    CHECK(filler.fill(0.05, 0.05, {0.006}, {0}, 1).empty());
}
