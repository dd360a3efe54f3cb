// RRTE normalisations against hand-computed numbers (docs/DESIGN.md §6).
//
// Drum D = 1 m, L = 1 m, grid 2x2x2 (cells 0.5 m). Cells used (i, j, k):
//   A = (0,0,0)  B = (1,1,1)  C = (1,0,0)  Z = (0,0,1)
// Window [0, 2) s, frames inside at t = 0.25, 1.0, 1.75 (F = 3); a frame at t = 2.0 is excluded.
//   occupancy A: 3 + 1 + 2 = 6 (mean 2), B: 1 + 3 + 1 = 5 (mean 5/3), C: 0 + 0 + 1 (mean 1/3)
// Selected (abrasive-media) events in the window: 4 J at A (t = 0, the window's start),
//   2 J at Z, 6 J at B, 8 J at C -> 20 J, 4 events; excluded: 100 J at B at t = 2 (the end),
//   1 J at t = −0.5, 50 J media-media at A.
// Radial (i, j) sums over z: (0,0) = 6 J, occ 6;  (1,1) = 6 J, occ 5;  (1,0) = 8 J, occ 1;
//   (0,1) = 0.  Axial (i, z) sums over j: (0,0) = 4, occ 6; (0,1) = 2, occ 0; (1,0) = 8, occ 1;
//   (1,1) = 6, occ 5.  N_run = 4 particles.
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/schema/error.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>

using namespace drumbeat;
using namespace drumbeat::analyzer;

namespace {

struct Case {
    schema::RunMeta meta;
    std::vector<schema::Frame> frames;
    schema::EventBatch events;
};

schema::CollisionEvent event(double t, const double* p, float e, std::uint8_t pair) {
    schema::CollisionEvent ev{};
    ev.time = t;
    for (int a = 0; a < 3; ++a) {
        ev.position[a] = static_cast<float>(p[a]);
    }
    ev.energy_tangential = e;
    ev.pair = pair;
    return ev;
}

Case make_case() {
    static const double a[3] = {-0.25, -0.25, 0.25};
    static const double b[3] = {0.25, 0.25, 0.75};
    static const double c[3] = {0.25, -0.25, 0.25};
    static const double z[3] = {-0.25, -0.25, 0.75};
    Case k;
    k.meta = test::RunMetaBuilder()
                 .drum(1.0, 1.0)
                 .species({{"abrasive", "abrasive", "ore", 0.05, 2700},
                           {"media", "media", "steel", 0.1, 7800}})
                 .particles({0, 1, 0, 1})
                 .build();
    const auto frame = [](double t, std::vector<const double*> where) {
        schema::Frame f;
        f.time = t;
        for (const double* p : where) {
            f.position.insert(f.position.end(), {static_cast<float>(p[0]), static_cast<float>(p[1]),
                                                 static_cast<float>(p[2])});
        }
        f.velocity.assign(f.position.size(), 0.0f);
        return f;
    };
    k.frames = {frame(-0.1, {c, c, c, c}), frame(0.25, {a, a, a, b}), frame(1.0, {a, b, b, b}),
                frame(1.75, {a, a, b, c}), frame(2.0, {c, c, c, c})};
    k.events.events = {event(-0.5, a, 1.0f, 1), event(0.0, a, 4.0f, 1),  event(0.5, c, 8.0f, 1),
                       event(1.0, z, 2.0f, 1),  event(1.0, a, 50.0f, 2), event(1.9, b, 6.0f, 1),
                       event(2.0, b, 100.0f, 1)};
    return k;
}

RrteResult run(const Case& k, const char* pairs, RrteOptions options) {
    const PairSelection sel(k.meta.pairs, pairs);
    const Grid grid(GridSpec{GridKind::cartesian, 2, 2, 0, 0.0}, 1.0, 1.0);
    RegionAccumulator acc({grid}, {{0.0, 2.0}}, sel, ParticleGroups(k.meta));
    acc.add(k.events);
    for (const auto& f : k.frames) {
        acc.add(f);
    }
    return compute_rrte(acc.totals(0, 0), grid, sel.names(), acc.particles().counted_total(),
                        options);
}

} // namespace

TEST_CASE("RRTE region normalisation, duration: hand-computed values and undefined cells",
          "[unit]") {
    const auto k = make_case();
    const RrteResult r = run(k, "abrasive-media", {});
    CHECK(r.events == 4);
    CHECK(r.energy == 20.0);
    CHECK(r.frames == 3);
    REQUIRE(r.time_divisor);
    CHECK(*r.time_divisor == 2.0);
    // radial (0,0) = 6 / (2 * 2); (1,1) = 6 / (5/3 * 2); (1,0): 1/3 particle < 1 -> undefined.
    CHECK(r.radial[0][0].value() == Approx(1.5).epsilon(1e-12));
    CHECK(r.radial[1][1].value() == Approx(1.8).epsilon(1e-12));
    CHECK_FALSE(r.radial[1][0].has_value());
    CHECK_FALSE(r.radial[0][1].has_value()); // empty cell
    // axial (0,0) = 4 / (2 * 2); (0,1) has 2 J but no particles -> undefined; (1,1) = 1.8.
    CHECK(r.axial_map[0][0].value() == Approx(1.0).epsilon(1e-12));
    CHECK_FALSE(r.axial_map[0][1].has_value());
    CHECK_FALSE(r.axial_map[1][0].has_value());
    CHECK(r.axial_map[1][1].value() == Approx(1.8).epsilon(1e-12));
    // total = 20 J / (4 particles * 2 s)
    CHECK(r.total_rrte.value() == Approx(2.5).epsilon(1e-12));
}

TEST_CASE("RRTE threshold, frames, run and none normalisations", "[unit]") {
    const auto k = make_case();
    SECTION("threshold 1/3 makes C defined, 2.5 makes A undefined") {
        const RrteResult low =
            run(k, "abrasive-media", {Normalize::region, TimeNorm::duration, 1.0 / 3.0});
        CHECK(low.radial[1][0].value() == Approx(12.0).epsilon(1e-9)); // 8 / (1/3 * 2)
        const RrteResult high =
            run(k, "abrasive-media", {Normalize::region, TimeNorm::duration, 2.5});
        CHECK_FALSE(high.radial[0][0].has_value());
        CHECK_THROWS_AS(run(k, "abrasive-media", {Normalize::region, TimeNorm::duration, 0.0}),
                        ConfigError);
    }
    SECTION("frames: T = 3 frames") {
        const RrteResult r = run(k, "abrasive-media", {Normalize::region, TimeNorm::frames, 1.0});
        CHECK(*r.time_divisor == 3.0);
        CHECK(r.radial[0][0].value() == Approx(1.0).epsilon(1e-12)); // 6 / (2 * 3)
        CHECK(r.radial[1][1].value() == Approx(1.2).epsilon(1e-12)); // 6 / (5/3 * 3)
        CHECK(r.total_rrte.value() == Approx(20.0 / 12.0).epsilon(1e-12));
    }
    SECTION("run: N_obj = 4 particles everywhere, empty cells are 0") {
        const RrteResult r = run(k, "abrasive-media", {Normalize::run, TimeNorm::duration, 1.0});
        CHECK(r.radial[0][0].value() == Approx(0.75).epsilon(1e-12));
        CHECK(r.radial[1][0].value() == Approx(1.0).epsilon(1e-12));
        CHECK(r.radial[0][1].value() == 0.0);
        CHECK(r.axial_map[0][1].value() == Approx(0.25).epsilon(1e-12));
    }
    SECTION("none: J/s; the map times T sums to the selected energy") {
        const RrteResult r = run(k, "abrasive-media", {Normalize::none, TimeNorm::duration, 1.0});
        CHECK(r.radial[0][0].value() == 3.0);
        CHECK(r.radial[1][0].value() == 4.0);
        CHECK(r.radial[1][1].value() == 3.0);
        CHECK(r.radial[0][1].value() == 0.0);
    }
    SECTION("pair filter all adds the 50 J media-media event at A") {
        const RrteResult r = run(k, "all", {Normalize::none, TimeNorm::duration, 1.0});
        CHECK(r.energy == 70.0);
        CHECK(r.radial[0][0].value() == 28.0);
        const RrteResult mm = run(k, "media-media", {Normalize::none, TimeNorm::duration, 1.0});
        CHECK(mm.energy == 50.0);
        CHECK(mm.events == 1);
    }
}

TEST_CASE("RRTE with no frames in the window: region and frames are undefined, never 0/0",
          "[unit]") {
    auto k = make_case();
    k.frames.clear();
    const RrteResult region = run(k, "abrasive-media", {});
    for (const auto& row : region.radial) {
        for (const auto& v : row) {
            CHECK_FALSE(v.has_value());
        }
    }
    CHECK(region.total_rrte.value() == Approx(2.5)); // duration + all particles: defined
    const RrteResult frames = run(k, "abrasive-media", {Normalize::run, TimeNorm::frames, 1.0});
    CHECK_FALSE(frames.total_rrte.has_value());
    CHECK_FALSE(frames.radial[0][0].has_value());
}

TEST_CASE("RRTE JSON carries the docs/DESIGN.md §7 fields with null where undefined", "[unit]") {
    const auto k = make_case();
    const auto j = to_json(run(k, "media-abrasive", {}));
    CHECK(j.at("grid").at("n") == 2);
    CHECK(j.at("grid").at("axial") == 2);
    CHECK(j.at("window") == nlohmann::json::array({0.0, 2.0}));
    CHECK(j.at("pairs") == nlohmann::json::array({"abrasive-media"}));
    CHECK(j.at("events") == 4);
    CHECK(j.at("energy") == 20.0);
    CHECK(j.at("total_rrte").get<double>() == Approx(2.5));
    CHECK(j.at("radial").size() == 2);
    CHECK(j.at("radial")[1][0].is_null());
    CHECK(j.at("radial")[0][0].get<double>() == Approx(1.5));
    CHECK(j.at("axial")[0].size() == 2);
    CHECK(j.at("normalize") == "region");
    CHECK(j.at("time_norm") == "duration");
    CHECK(parse_normalize("run") == Normalize::run);
    CHECK_THROWS_AS(parse_normalize("regions"), ConfigError);
    CHECK_THROWS_AS(parse_time_norm("steps"), ConfigError);
}

TEST_CASE("Sliding windows and the total-RRTE series", "[unit]") {
    const auto w = sliding_windows(0.0, 1.0, 0.4, 0.2);
    REQUIRE(w.size() == 4); // [0,.4) [.2,.6) [.4,.8) [.6,1.0)
    CHECK(w[3].t0 == Approx(0.6));
    CHECK(w[3].t1 == Approx(1.0));
    CHECK_THROWS_AS(sliding_windows(0.0, 1.0, 0.0, 0.2), ConfigError);
    CHECK_THROWS_AS(sliding_windows(0.0, 1e9, 1.0, 1e-6), ConfigError);
    // Wider than the range: named as such (it used to return no window, which the RRTE pass
    // then refused as "no window given").
    CHECK_THROWS_WITH(sliding_windows(0.0, 1.0, 1.5, 0.2),
                      Catch::Matchers::Contains("longer than the run's range"));
    CHECK(sliding_windows(0.0, 1.0, 1.0, 0.2).size() == 1);

    const auto k = make_case();
    const PairSelection sel(k.meta.pairs, "abrasive-media");
    RegionAccumulator acc({Grid(GridSpec{GridKind::cartesian, 1, 1, 0, 0.0}, 1.0, 1.0)},
                          sliding_windows(0.0, 2.0, 1.0, 0.5), sel, ParticleGroups(k.meta));
    acc.add(k.events);
    const auto series = total_rrte_series(acc, 0, TimeNorm::duration);
    REQUIRE(series.size() == 3);     // [0,1) [0.5,1.5) [1,2)
    CHECK(series[0].energy == 12.0); // 4 + 8
    CHECK(series[1].energy == 10.0); // 8 + 2
    CHECK(series[2].energy == 8.0);  // 2 + 6
    CHECK(series[2].total_rrte.value() == Approx(8.0 / 4.0));
}
