// Lacey index on hand-computed 2-cell cases (docs/PHYSICS.md §6).
// Drum D = 1, L = 1, grid 1x1x2: cell A = z < 0.5, cell B = z >= 0.5.
// Media r = 2 r_a, so one media particle is 8 abrasive volumes (unit v_a below).
//   A: 2 media + 4 abrasive -> V = 20, x = 16/20 = 0.8, n = 6
//   B: 1 media + 8 abrasive -> V = 16, x = 8/16 = 0.5, n = 9
//   p = 24/36 = 2/3; S² (w = n) = (6 (2/15)² + 9 (1/6)²)/15 = 107/4500; σ₀² = 2/9;
//   σ_r² = p q (p·1 + q·8)/W, W = 18 -> (2/9)(10/3)/18 = 10/243.
#include "drumbeat/analyzer/lacey_index.hpp"
#include "drumbeat/schema/error.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>

using namespace drumbeat;
using namespace drumbeat::analyzer;

namespace {

struct Config {
    schema::RunMeta meta;
    schema::Frame frame;
};

Config make(std::vector<std::pair<int, int>> cells, float r_media, float r_abrasive) {
    Config c;
    std::vector<std::uint8_t> species;
    for (std::size_t k = 0; k < cells.size(); ++k) {
        const float z = k == 0 ? 0.25f : 0.75f;
        for (int m = 0; m < cells[k].first + cells[k].second; ++m) {
            const bool media = m < cells[k].first;
            species.push_back(media ? 1 : 0);
            c.frame.position.insert(c.frame.position.end(), {0.01f * m, -0.1f, z});
        }
    }
    c.frame.velocity.assign(c.frame.position.size(), 0.0f);
    c.meta = test::RunMetaBuilder()
                 .drum(1.0, 1.0)
                 .species({{"abrasive", "abrasive", "ore", 2.0 * r_abrasive, 2700},
                           {"media", "media", "steel", 2.0 * r_media, 7800}})
                 .particles(species)
                 .build();
    return c;
}

LaceyOptions opts(std::size_t n_min, bool weight_by_count = true) {
    return {GridSpec{GridKind::cartesian, 1, 2, 0, 0.0}, n_min, weight_by_count};
}

} // namespace

TEST_CASE("Lacey: two cells, count weights, two sizes (Poole)", "[unit]") {
    const auto c = make({{2, 4}, {1, 8}}, 0.02f, 0.01f);
    const LaceyResult r = LaceyIndex(c.meta, opts(5)).evaluate(c.frame);
    CHECK(r.drum.p == Approx(2.0 / 3.0).epsilon(1e-6));
    CHECK(r.drum.s2 == Approx(107.0 / 4500.0).epsilon(1e-5));
    CHECK(r.drum.sigma0_2 == Approx(2.0 / 9.0).epsilon(1e-6));
    CHECK(r.drum.sigmar_2 == Approx(10.0 / 243.0).epsilon(1e-5));
    const double m = (2.0 / 9.0 - 107.0 / 4500.0) / (2.0 / 9.0 - 10.0 / 243.0);
    CHECK(r.drum.index.value() == Approx(m).epsilon(1e-5));
    CHECK(r.drum.cells_kept == 2);
    CHECK(r.drum.kept_particle_fraction == 1.0);
    // Radial section 0 = cell A alone: p = 0.8, S² = 0, σ_r² = 0.16 (0.8 + 0.2·8)/20 = 0.0192.
    REQUIRE(r.sections.size() == 2);
    CHECK(r.sections[0].index.value() == Approx(0.16 / (0.16 - 0.0192)).epsilon(1e-5));
}

TEST_CASE("Lacey: unit weights, n_min dropping a cell, segregated and undefined", "[unit]") {
    const auto c = make({{2, 4}, {1, 8}}, 0.02f, 0.01f);
    const LaceyResult w1 = LaceyIndex(c.meta, opts(5, false)).evaluate(c.frame);
    CHECK(w1.drum.s2 == Approx(41.0 / 1800.0).epsilon(1e-5));
    // n_min = 7 keeps only B: S² = (1/2 − 2/3)² = 1/36, W = 16, σ_r² = (2/9)(10/3)/16 = 5/108.
    const LaceyResult b = LaceyIndex(c.meta, opts(7)).evaluate(c.frame);
    CHECK(b.drum.cells_kept == 1);
    CHECK(b.drum.kept_particle_fraction == Approx(9.0 / 15.0));
    CHECK(b.drum.index.value() ==
          Approx((2.0 / 9.0 - 1.0 / 36.0) / (2.0 / 9.0 - 5.0 / 108.0)).epsilon(1e-5));
    CHECK_FALSE(b.sections[0].index.has_value()); // section 0 has no kept cell
    // Equal sizes, fully segregated (4 media | 4 abrasive): S² = σ₀² = 1/4 -> M = 0.
    const auto seg = make({{4, 0}, {0, 4}}, 0.01f, 0.01f);
    CHECK(LaceyIndex(seg.meta, opts(2)).evaluate(seg.frame).drum.index.value() ==
          Approx(0.0).margin(1e-9));
    CHECK_THROWS_AS(LaceyIndex(seg.meta, opts(0)), ConfigError);
    const auto j = to_json(b);
    CHECK(j.at("sections")[0].at("index").is_null());
}
