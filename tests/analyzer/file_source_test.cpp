// File replay (FileSource) against answers known by construction: the synthetic run of
// file_test_runs.hpp, analysed through the same RegionAccumulator/compute_rrte code the CLI uses.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "file_test_runs.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <numeric>

using namespace drumbeat;
using namespace drumbeat::analyzer;
using drumbeat::test::Cell;

namespace {

std::filesystem::path known_run() {
    static const auto path = [] {
        const auto p = test::shared_temp_dir("file-source") / "known.h5";
        test::write_known_run(p);
        return p;
    }();
    return path;
}

struct Replayed {
    std::vector<RrteResult> results;
    ReplayStats stats;
};

Replayed replay(const std::vector<GridSpec>& specs, const std::vector<TimeWindow>& windows,
                RrteOptions options, const std::string& pairs = "abrasive-media") {
    const auto src = FileSource::open(known_run());
    std::vector<Grid> grids;
    for (const auto& s : specs) {
        grids.emplace_back(s, test::kD, test::kL);
    }
    const PairSelection sel(src.meta().pairs, pairs);
    const ParticleGroups groups(src.meta());
    RegionAccumulator acc(grids, windows, sel, groups);
    Replayed r;
    r.stats = src.replay(acc, 100); // small batches: windows cut across batches
    for (std::size_t g = 0; g < grids.size(); ++g) {
        for (std::size_t w = 0; w < windows.size(); ++w) {
            r.results.push_back(compute_rrte(acc.totals(g, w), acc.grids()[g], sel.names(),
                                             groups.counted_total(), options));
        }
    }
    return r;
}

GridSpec grid_n(int n) {
    GridSpec s;
    s.n = n;
    return s;
}

/// Expected cell of a point of `cell` (grid 20) on a Cartesian grid of n (N' = n/2).
Cell cell_on(Cell c, int n) {
    const auto x = test::centre(c);
    const double h = test::kD / n;
    const double hz = test::kL / std::round(test::kL * n / test::kD);
    return {static_cast<int>(std::floor((x[0] + test::kD / 2) / h)),
            static_cast<int>(std::floor((x[1] + test::kD / 2) / h)),
            static_cast<int>(std::floor(x[2] / hz))};
}

} // namespace

TEST_CASE("File replay reads only the window and gives the known RRTE maps", "[integration]") {
    RrteOptions none;
    none.normalize = Normalize::none;
    const auto r = replay({grid_n(20)}, {{0.2, 0.6}}, none);
    // Only the window's rows and frames: 420 chosen events (all pairs), frames 0.2 … 0.5.
    CHECK(r.stats.events_read == 420);
    CHECK(r.stats.frames_read == 4);
    const auto& res = r.results.at(0);
    const double t = 0.4;
    CHECK(res.events == 380);
    const double e_sel = test::chosen_energy(1, [](Cell) { return true; });
    CHECK(res.energy == Approx(e_sel).epsilon(1e-12)); // no 1e20 J event leaked in
    REQUIRE(res.radial.size() == 20);
    REQUIRE(res.axial_map.size() == 20);
    REQUIRE(res.axial_map[0].size() == 10);
    for (int i = 0; i < 20; ++i) {
        for (int j = 0; j < 20; ++j) {
            const double e =
                test::chosen_energy(1, [&](Cell c) { return c.i == i && c.j == j; }) / t;
            REQUIRE(res.radial[i][j].has_value());
            CHECK(*res.radial[i][j] == Approx(e).margin(1e-15));
        }
        for (int k = 0; k < 10; ++k) {
            const double e =
                test::chosen_energy(1, [&](Cell c) { return c.i == i && c.k == k; }) / t;
            CHECK(*res.axial_map[i][k] == Approx(e).margin(1e-15));
        }
    }
    CHECK(*res.total_rrte == Approx(e_sel / (6 * t)).epsilon(1e-12));
}

TEST_CASE("File replay: region normalisation from the window's frames, null where empty",
          "[integration]") {
    const auto r = replay({grid_n(20)}, {{0.2, 0.6}}, {});
    const auto& res = r.results.at(0);
    CHECK(res.frames == 4);
    // Particles per column (i, j): (3,4) 2, (10,10) 2, (10,11) 1, (15,2) 1.
    CHECK(*res.radial[3][4] == Approx(100 * 1e-3 / (2 * 0.4)).epsilon(1e-6));
    CHECK(*res.radial[10][10] == Approx(200 * 2e-3 / (2 * 0.4)).epsilon(1e-6));
    CHECK(*res.radial[10][11] == Approx(50 * 5e-4 / (1 * 0.4)).epsilon(1e-6));
    CHECK(*res.radial[15][2] == 0.0);
    CHECK_FALSE(res.radial[0][0].has_value()); // 30 events but no particle: undefined
    CHECK_FALSE(res.radial[5][5].has_value());
    // Axial (i, z): (10, 5) holds abrasive P2 and P5 → 2 particles.
    CHECK(*res.axial_map[10][5] == Approx((200 * 2e-3 + 50 * 5e-4) / (2 * 0.4)).epsilon(1e-6));
    CHECK(*res.axial_map[3][2] == Approx(100 * 1e-3 / 0.4).epsilon(1e-6));
    CHECK_FALSE(res.axial_map[3][3].has_value());
}

TEST_CASE("File replay: several grids and windows in one pass, sums equal the window energy",
          "[integration]") {
    RrteOptions none;
    none.normalize = Normalize::none;
    GridSpec cyl;
    cyl.kind = GridKind::cylindrical;
    cyl.n = 10;
    const std::vector<TimeWindow> windows{{0.2, 0.4}, {0.4, 0.6}, {0.2, 0.6}, {0.0, 1.0}};
    const auto r = replay({grid_n(10), grid_n(20), grid_n(37), cyl}, windows, none);
    CHECK(r.stats.spans == 1); // merged into [0, 1)
    const double e_sel = test::chosen_energy(1, [](Cell) { return true; });
    const auto in_circle = [](Cell c) {
        const auto x = test::centre(c);
        return std::hypot(x[0], x[1]) < test::kD / 2;
    };
    for (std::size_t g = 0; g < 4; ++g) {
        // The cylindrical grid leaves out the corner cell (0, 0, 0): 30 events outside.
        const double e_in = g == 3 ? test::chosen_energy(1, in_circle) : e_sel;
        const std::uint64_t n_in = g == 3 ? 350 : 380;
        CHECK(r.results[g * 4 + 2].outside_events == 380 - n_in);
        const auto& a = r.results[g * 4 + 0];
        const auto& b = r.results[g * 4 + 1];
        const auto& ab = r.results[g * 4 + 2];
        CHECK(a.energy + b.energy == Approx(e_in).epsilon(1e-12));
        CHECK(a.events + b.events == n_in);
        CHECK(ab.energy == Approx(e_in).epsilon(1e-12));
        double sum = 0.0;
        for (const auto& row : ab.radial) {
            for (const auto& v : row) {
                sum += v.value_or(0.0);
            }
        }
        CHECK(sum * 0.4 == Approx(e_in).epsilon(1e-9));
        CHECK(r.results[g * 4 + 3].energy > 1e20); // the whole run includes the huge events
    }
    // Each chosen cell lands where the formula puts it, for N = 10 and 37.
    for (const int n : {10, 37}) {
        const auto& res = r.results[(n == 10 ? 0 : 2) * 4 + 2];
        for (const auto& c : test::chosen()) {
            if (c.pair != 1) {
                continue;
            }
            const Cell e = cell_on(c.cell, n);
            const double expect = test::chosen_energy(1, [&](Cell d) {
                const Cell f = cell_on(d, n);
                return f.i == e.i && f.j == e.j;
            });
            CHECK(*res.radial[e.i][e.j] * 0.4 == Approx(expect).epsilon(1e-9));
        }
    }
    // Cylindrical: ring floor(r / 0.01), sector floor(theta / (2 pi / 40)).
    const auto& cy = r.results[3 * 4 + 2];
    for (const auto& c : test::chosen()) {
        if (c.pair != 1 || !in_circle(c.cell)) {
            continue;
        }
        const auto x = test::centre(c.cell);
        const double rr = std::hypot(x[0], x[1]);
        double th = std::atan2(x[1], x[0]);
        th = th < 0 ? th + 2 * std::numbers::pi : th;
        const int ring = static_cast<int>(rr / 0.01);
        const int sector = static_cast<int>(th / (2 * std::numbers::pi / 40));
        CHECK(cy.radial[ring][sector].value_or(0.0) * 0.4 >= c.energy * c.count * (1 - 1e-6));
    }
}

TEST_CASE("File replay: disjoint windows read separately, window edges half-open",
          "[integration]") {
    RrteOptions none;
    none.normalize = Normalize::none;
    // [0.2, 0.2 + dt) holds exactly the first chosen event (at 0.2 exactly); [0.59, 0.6) excludes
    // the huge event at 0.6.
    const auto r = replay({grid_n(20)}, {{0.2, 0.2 + 1e-6}, {0.59, 0.6}}, none, "all");
    CHECK(r.stats.spans == 2);
    CHECK(r.results[0].events == 1);
    CHECK(r.results[1].energy < 1e3);
    CHECK(r.results[1].events > 0);
}

TEST_CASE("File source: span, merge and frames_in", "[unit]") {
    const auto src = FileSource::open(known_run());
    CHECK(src.span().t0 == 0.0);
    CHECK(src.span().t1 == 1.0);
    const auto m = FileSource::merge({{0.5, 0.7}, {0.1, 0.2}, {0.2, 0.3}, {0.6, 0.9}});
    REQUIRE(m.size() == 2);
    CHECK(m[0].t0 == 0.1);
    CHECK(m[0].t1 == 0.3);
    CHECK(m[1].t0 == 0.5);
    CHECK(m[1].t1 == 0.9);
    CHECK(src.frames_in({{0.2, 0.6}}) == std::vector<std::uint64_t>{2, 3, 4, 5});
    CHECK(src.frames_in({{0.25, 0.3}}).empty());
    CHECK_THROWS_AS(FileSource::open(known_run().parent_path() / "missing.h5"), IoError);
}

TEST_CASE("File replay on several threads gives the serial sums bit for bit", "[integration]") {
    // The reading thread hands over the same batches in the same order and each grid is binned
    // by one thread: every sum of every (grid, window) is the serial one, bit for bit. Batches
    // of 37 rows: many hand-overs, windows cut across batches.
    const auto src = FileSource::open(known_run());
    const std::vector<TimeWindow> windows = {{0.0, 1.0}, {0.25, 0.75}, {0.5, 2.0}};
    const PairSelection sel(src.meta().pairs, "all");
    const ParticleGroups groups(src.meta());
    const auto totals = [&](unsigned threads) {
        std::vector<Grid> grids;
        for (const int n : {10, 20, 37}) {
            grids.emplace_back(grid_n(n), test::kD, test::kL);
        }
        RegionAccumulator acc(grids, windows, sel, groups);
        const ReplayStats stats = src.replay(acc, 37, threads);
        std::vector<RegionTotals> out;
        for (std::size_t g = 0; g < grids.size(); ++g) {
            for (std::size_t w = 0; w < windows.size(); ++w) {
                out.push_back(acc.totals(g, w));
            }
        }
        return std::pair{out, stats};
    };
    const auto [serial, serial_stats] = totals(1);
    REQUIRE(serial_stats.events_read > 0);
    for (const unsigned threads : {2u, 3u, 0u}) {
        INFO("threads " << threads);
        const auto [parallel, stats] = totals(threads);
        CHECK(stats.events_read == serial_stats.events_read);
        CHECK(stats.frames_read == serial_stats.frames_read);
        REQUIRE(parallel.size() == serial.size());
        for (std::size_t k = 0; k < serial.size(); ++k) {
            INFO("result " << k);
            CHECK(std::memcmp(parallel[k].energy.data(), serial[k].energy.data(),
                              serial[k].energy.size() * sizeof(double)) == 0);
            CHECK(parallel[k].events == serial[k].events);
            CHECK(parallel[k].occupancy == serial[k].occupancy);
            CHECK(std::memcmp(&parallel[k].outside_energy, &serial[k].outside_energy,
                              sizeof(double)) == 0);
            CHECK(parallel[k].selected_events == serial[k].selected_events);
        }
    }
}

TEST_CASE("File replay sums equal a per-event loop in file order bit for bit for any batch size",
          "[integration]") {
    // Reference: every event of a run with random energies (synthetic_run.hpp, scaled over 12
    // decades) in file order,
    // read as records, its cell from Grid::cell_of, added one by one. The replay compacts the
    // selected events per batch and bins them grid by grid; each cell's sum (about 1000 events
    // of a 4 x 4 grid) must still be the file-order sum, bit for bit, whatever the batch size
    // (37 rows: not whole chunks; 256: the chunk; 2^20: one batch) and threads.
    const auto path = test::fresh_temp_dir("file-source-order") / "random.h5";
    {
        schema::RunMeta meta = test::synthetic_meta(5, 40);
        meta.drum_diameter = 0.2;
        meta.drum_length = 0.05;
        auto writer = schema::RunFileWriter::create(path, meta, {256, 64, {}});
        for (std::uint64_t i = 0; i < 20000; i += 1000) {
            // Energies over 12 decades: their double sums round, so the order of adding shows.
            schema::EventBatch b = test::synthetic_batch(5, i, 1000, false, 40);
            for (std::size_t k = 0; k < b.size(); ++k) {
                const float scale = std::pow(10.0f, -static_cast<float>((i + k) % 12));
                b.events[k].energy_normal *= scale;
                b.events[k].energy_tangential *= scale;
                b.events[k].energy_rolling *= scale;
            }
            writer.append_events(b);
        }
        writer.close(0.02);
    }
    const auto src = FileSource::open(path);
    const TimeWindow window{0.001, 0.0095};
    const PairSelection sel(src.meta().pairs, "all");
    const ParticleGroups groups(src.meta());
    const Grid grid(grid_n(4), 0.2, 0.05);
    std::vector<double> energy(static_cast<std::size_t>(grid.cell_count()), 0.0);
    std::vector<std::uint64_t> events(energy.size(), 0);
    src.for_each_event_batch({window}, [&](const schema::EventBatch& b) {
        for (const auto& e : b.events) {
            const std::int32_t c = grid.cell_of(e.position[0], e.position[1], e.position[2]);
            if (c >= 0) {
                energy[static_cast<std::size_t>(c)] += static_cast<double>(e.energy());
                ++events[static_cast<std::size_t>(c)];
            }
        }
    });
    REQUIRE(std::accumulate(events.begin(), events.end(), std::uint64_t{0}) > 10000);
    for (const std::size_t rows : {std::size_t{37}, std::size_t{256}, std::size_t{1} << 20}) {
        for (const unsigned threads : {1u, 2u}) {
            INFO("batch rows " << rows << ", threads " << threads);
            RegionAccumulator acc({grid}, {window}, sel, groups);
            src.replay(acc, rows, threads);
            const RegionTotals t = acc.totals(0, 0);
            CHECK(t.events == events);
            CHECK(std::memcmp(t.energy.data(), energy.data(), energy.size() * sizeof(double)) == 0);
        }
    }
}
