// RegionAccumulator: events at chosen points land in the cell the test computes; sums over maps
// equal the selected energy the test sums directly; window edges; several grids and windows in
// one pass; batch splitting does not change the sums; throughput (hidden [.slow] benchmark).
#include "drumbeat/analyzer/region_accumulator.hpp"
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/schema/error.hpp"
#include "run_meta_builder.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>
#include <random>

using namespace drumbeat;
using namespace drumbeat::analyzer;

namespace {

schema::RunMeta make_meta(double d, double l, std::size_t particles) {
    // Pairs: 1 = abrasive-media, 2 = media-media.
    return test::RunMetaBuilder()
        .drum(d, l)
        .species({{"abrasive", "abrasive", "ore", 0.006, 2700},
                  {"media", "media", "steel", 0.012, 7800}})
        .particles(std::vector<std::uint8_t>(particles, 0))
        .build();
}

schema::CollisionEvent event(double t, double x, double y, double z, float e, std::uint8_t pair) {
    schema::CollisionEvent ev{};
    ev.time = t;
    ev.position[0] = static_cast<float>(x);
    ev.position[1] = static_cast<float>(y);
    ev.position[2] = static_cast<float>(z);
    ev.energy_normal = e;
    ev.pair = pair;
    return ev;
}

GridSpec cart(int n) {
    return GridSpec{GridKind::cartesian, n, std::nullopt, 0, 0.0};
}

} // namespace

TEST_CASE("Each event at a chosen cell lands there, N = 10, 20, 37", "[unit]") {
    const double d = 0.5;
    const double l = 0.25; // N' = N / 2 (rounded half up for 37: 18.5 -> 19)
    const auto meta = make_meta(d, l, 0);
    const PairSelection pairs(meta.pairs, "abrasive-media");
    for (const int n : {10, 20, 37}) {
        const int nz = (n + 1) / 2;
        RegionAccumulator acc({Grid(cart(n), d, l)}, {{0.0, 1.0}}, pairs, ParticleGroups(meta));
        std::vector<double> expected(static_cast<std::size_t>(n * n * nz), 0.0);
        schema::EventBatch batch;
        int m = 0;
        for (int i = 0; i < n; i += 2) {
            for (int j = 0; j < n; j += 3) {
                for (int k = 0; k < nz; k += 2) {
                    const float e = static_cast<float>(1 + (m++ % 7));
                    batch.events.push_back(event(1e-6 * m, -d / 2 + (i + 0.5) * d / n,
                                                 -d / 2 + (j + 0.5) * d / n, (k + 0.5) * l / nz, e,
                                                 1));
                    expected[static_cast<std::size_t>((i * n + j) * nz + k)] += e;
                }
            }
        }
        acc.add(batch);
        const RegionTotals t = acc.totals(0, 0);
        REQUIRE(acc.grids()[0].n_z() == nz);
        CHECK(t.energy == expected); // exact: small integers
        CHECK(t.selected_events == static_cast<std::uint64_t>(m));
        CHECK(t.outside_events == 0);
    }
}

TEST_CASE("Sum over radial and axial maps equals the window's selected energy on every grid",
          "[unit]") {
    const double d = 0.4;
    const double l = 0.3;
    const auto meta = make_meta(d, l, 10);
    const PairSelection pairs(meta.pairs, "abrasive-media,media-wall");
    std::vector<Grid> grids;
    for (const int n : {10, 20, 37}) {
        grids.emplace_back(cart(n), d, l);
    }
    grids.emplace_back(GridSpec{GridKind::cylindrical, 8, 9, 16, 0.0}, d, l);
    const std::vector<TimeWindow> windows = {{0.0, 1.0}, {0.5, 1.5}, {1.0, 2.0}, {0.3, 0.30001}};
    RegionAccumulator acc(grids, windows, pairs, ParticleGroups(meta));

    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> expected(windows.size(), 0.0);
    std::vector<double> expected_cyl(windows.size(), 0.0);
    std::vector<std::uint64_t> count(windows.size(), 0);
    double t = 0.0;
    for (int b = 0; b < 7; ++b) {
        schema::EventBatch batch;
        for (int k = 0; k < 3000; ++k) {
            t += 2.2e-4 * u(rng);
            const double x = (u(rng) - 0.5) * d;
            const double y = (u(rng) - 0.5) * d;
            const double z = u(rng) * l;
            const auto pair = static_cast<std::uint8_t>(k % 5);
            const auto e = static_cast<float>(1e-6 * (1.0 + 100.0 * u(rng)));
            batch.events.push_back(event(t, x, y, z, e, pair));
            const double xf = batch.events.back().position[0];
            const double yf = batch.events.back().position[1];
            for (std::size_t w = 0; w < windows.size(); ++w) {
                if (t >= windows[w].t0 && t < windows[w].t1 && (pair == 1 || pair == 4)) {
                    expected[w] += e;
                    ++count[w];
                    if (xf * xf + yf * yf <= d * d / 4) {
                        expected_cyl[w] += e;
                    }
                }
            }
        }
        acc.add(batch);
    }
    REQUIRE(t > 2.0);
    const RrteOptions none{Normalize::none, TimeNorm::duration, 1.0};
    for (std::size_t g = 0; g < grids.size(); ++g) {
        for (std::size_t w = 0; w < windows.size(); ++w) {
            const RegionTotals tot = acc.totals(g, w);
            const double want =
                grids[g].kind() == GridKind::cartesian ? expected[w] : expected_cyl[w];
            CHECK(tot.selected_energy == Approx(want).epsilon(1e-12).margin(1e-300));
            if (grids[g].kind() == GridKind::cartesian) {
                CHECK(tot.selected_events == count[w]);
                CHECK(tot.outside_events == 0);
            } else {
                CHECK(tot.selected_events + tot.outside_events == count[w]);
                CHECK(tot.outside_energy == Approx(expected[w] - want).epsilon(1e-9).margin(1e-15));
            }
            const RrteResult r = compute_rrte(tot, grids[g], pairs.names(), 10, none);
            double radial = 0.0;
            double axial = 0.0;
            for (const auto& row : r.radial) {
                for (const auto& v : row) {
                    radial += v.value();
                }
            }
            for (const auto& row : r.axial_map) {
                for (const auto& v : row) {
                    axial += v.value();
                }
            }
            const double tw = windows[w].duration();
            CHECK(radial * tw == Approx(want).epsilon(1e-9).margin(1e-300));
            CHECK(axial * tw == Approx(want).epsilon(1e-9).margin(1e-300));
        }
    }
}

TEST_CASE("Window edges: an event at t0 is included, one at t1 excluded", "[unit]") {
    const auto meta = make_meta(1.0, 1.0, 0);
    const PairSelection pairs(meta.pairs, "abrasive-media");
    RegionAccumulator acc({Grid(cart(2), 1.0, 1.0)}, {{1.0, 2.0}, {2.0, 3.0}}, pairs,
                          ParticleGroups(meta));
    schema::EventBatch batch;
    batch.events = {event(0.999999, 0.1, 0.1, 0.1, 1.0f, 1), event(1.0, 0.1, 0.1, 0.1, 2.0f, 1),
                    event(1.5, 0.1, 0.1, 0.1, 4.0f, 1), event(2.0, 0.1, 0.1, 0.1, 8.0f, 1),
                    event(3.0, 0.1, 0.1, 0.1, 16.0f, 1)};
    acc.add(batch);
    CHECK(acc.totals(0, 0).selected_energy == 6.0);
    CHECK(acc.totals(0, 0).selected_events == 2);
    CHECK(acc.totals(0, 1).selected_energy == 8.0);
    CHECK(acc.totals(0, 1).selected_events == 1);
    CHECK(acc.events_seen() == 5);
    CHECK_THROWS_AS(
        RegionAccumulator({Grid(cart(2), 1.0, 1.0)}, {{2.0, 2.0}}, pairs, ParticleGroups(meta)),
        ConfigError);
    CHECK_THROWS_AS(RegionAccumulator({}, {{0.0, 1.0}}, pairs, ParticleGroups(meta)), ConfigError);
}

TEST_CASE("Pair filters: only selected pairs enter, outside events are counted", "[unit]") {
    const auto meta = make_meta(1.0, 1.0, 0);
    schema::EventBatch batch;
    batch.events = {event(0.1, -0.25, -0.25, 0.25, 1.0f, 0),
                    event(0.2, -0.25, -0.25, 0.25, 2.0f, 1),
                    event(0.3, -0.25, -0.25, 0.25, 4.0f, 2), event(0.4, 0.25, 0.25, 0.75, 8.0f, 4),
                    event(0.5, 0.7, 0.0, 0.5, 16.0f, 1)}; // x = 0.7 > D/2: outside
    const auto run = [&](const char* list) {
        RegionAccumulator acc({Grid(cart(2), 1.0, 1.0)}, {{0.0, 1.0}},
                              PairSelection(meta.pairs, list), ParticleGroups(meta));
        acc.add(batch);
        return acc.totals(0, 0);
    };
    CHECK(run("abrasive-media").selected_energy == 2.0);
    CHECK(run("abrasive-media").outside_events == 1);
    CHECK(run("abrasive-media").outside_energy == 16.0);
    CHECK(run("media-media,abrasive-abrasive").selected_energy == 5.0);
    CHECK(run("media-wall").energy[7] == 8.0); // cell (1,1,1)
    CHECK(run("all").selected_energy == 15.0);
    CHECK(run("all").energy[1] == 0.0);
}

TEST_CASE("Splitting the events into batches (live vs replay) gives identical sums", "[unit]") {
    const auto meta = make_meta(0.3, 0.3, 0);
    const PairSelection pairs(meta.pairs, "all");
    std::vector<schema::CollisionEvent> all;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 5000; ++k) {
        all.push_back(event(k * 1e-3, (u(rng) - 0.5) * 0.3, (u(rng) - 0.5) * 0.3, u(rng) * 0.3,
                            static_cast<float>(u(rng)), static_cast<std::uint8_t>(k % 5)));
    }
    const auto make = [&] {
        return RegionAccumulator({Grid(cart(10), 0.3, 0.3), Grid(cart(7), 0.3, 0.3)},
                                 {{0.0, 2.0}, {1.0, 4.5}}, pairs, ParticleGroups(meta));
    };
    RegionAccumulator whole = make();
    RegionAccumulator pieces = make();
    schema::EventBatch one;
    one.events = all;
    whole.add(one);
    std::size_t at = 0;
    for (std::size_t size : {1u, 7u, 1000u, 0u, 3000u, 992u}) {
        schema::EventBatch b;
        b.events.assign(all.begin() + static_cast<std::ptrdiff_t>(at),
                        all.begin() + static_cast<std::ptrdiff_t>(at + size));
        at += size;
        pieces.add(b);
    }
    REQUIRE(at == all.size());
    for (std::size_t g = 0; g < 2; ++g) {
        for (std::size_t w = 0; w < 2; ++w) {
            CHECK(whole.totals(g, w).energy == pieces.totals(g, w).energy);
            CHECK(whole.totals(g, w).events == pieces.totals(g, w).events);
        }
    }
}

TEST_CASE("Accumulator throughput on 10 M synthetic events", "[.slow]") {
    const double d = 0.5;
    const double l = 0.5;
    const auto meta = make_meta(d, l, 0);
    const PairSelection pairs(meta.pairs, "abrasive-media");
    constexpr std::size_t total = 10'000'000;
    constexpr std::size_t batch_size = 1 << 16;
    std::vector<schema::EventBatch> batches;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double expected = 0.0;
    for (std::size_t k = 0; k < total; ++k) {
        if (k % batch_size == 0) {
            batches.emplace_back();
            batches.back().events.reserve(batch_size);
        }
        const auto pair = static_cast<std::uint8_t>(k % 3 == 0 ? 2 : 1);
        const auto e = static_cast<float>(u(rng));
        batches.back().events.push_back(event(static_cast<double>(k) * 1e-7, (u(rng) - 0.5) * d,
                                              (u(rng) - 0.5) * d, u(rng) * l, e, pair));
        expected += pair == 1 ? e : 0.0;
    }
    for (const int grids : {1, 3}) {
        std::vector<Grid> g;
        for (int m = 0; m < grids; ++m) {
            g.emplace_back(cart(std::array<int, 3>{20, 10, 37}[static_cast<std::size_t>(m)]), d, l);
        }
        RegionAccumulator acc(g, {{0.0, 10.0}}, pairs, ParticleGroups(meta));
        const auto start = std::chrono::steady_clock::now();
        const std::clock_t cpu0 = std::clock();
        for (const auto& b : batches) {
            acc.add(b);
        }
        const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("RegionAccumulator: %d grid(s), 1 window: %.1f M events/s wall (%.3f s for "
                    "10 M), %.1f M events/s CPU time\n",
                    grids, total / s / 1e6, s, total / cpu / 1e6);
        CHECK(acc.totals(0, 0).selected_energy == Approx(expected).epsilon(1e-9));
    }
}
