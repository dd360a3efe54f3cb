// The query service's cached binning (CachedRun::replay through PositionBuckets and
// CachedBinner) against the file replay (FileSource::replay, the uncached reference): the same
// sums bit for bit for Cartesian grids, windows and pair selections; the same to round-off,
// and the same for any thread count, when a window spans several blocks; and the cache's
// budget refusing a run that does not fit while the service keeps answering.
#include "drumbeat/analyzer/cached_run.hpp"
#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/analyzer/query_service.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "drumbeat/schema/version.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>

using namespace drumbeat;
using namespace drumbeat::analyzer;
using nlohmann::json;

namespace {

constexpr double kD = 0.3; // m
constexpr double kL = 0.1; // m

schema::RunMeta cached_meta() {
    return test::RunMetaBuilder()
        .current_schema()
        .run_id("0123456789abcdef0123456789abcdef")
        .drum(kD, kL)
        .species({{"abrasive", "abrasive", "ore", 0.004, 2700},
                  {"media", "media", "steel", 0.008, 7800}})
        .particles(40, [](std::size_t p) { return static_cast<std::uint8_t>(p % 2); })
        .build();
}

/// `n` events over 10 s: uniform points in and a little beyond the drum's box, one in eight
/// exactly on a boundary of the 10-, 20- or 7-cell grids or one float step beside it, a few
/// NaN; energies spread over twelve decades (40 bits, so that double sums of them round and the sum
/// order shows); pairs 0..4.
void write_cached_run(const std::filesystem::path& path, std::size_t n) {
    auto w = schema::RunFileWriter::create(path, cached_meta());
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-0.02, 1.02);
    std::uniform_int_distribution<int> pick(0, 7);
    std::uniform_int_distribution<int> edge(0, 20);
    std::uniform_real_distribution<double> decade(-14.0, -2.0);
    const double size[3] = {kD, kD, kL};
    const double origin[3] = {-0.5 * kD, -0.5 * kD, 0.0};
    schema::EventBatch b;
    for (std::size_t r = 0; r < n; ++r) {
        schema::CollisionEvent e{};
        e.time = 10.0 * static_cast<double>(r) / static_cast<double>(n);
        for (int a = 0; a < 3; ++a) {
            float v = static_cast<float>(origin[a] + size[a] * u(rng));
            if (pick(rng) == 0) { // on a cell boundary of one of the grids, or a float step off
                const int cells = pick(rng) < 3 ? 7 : (pick(rng) < 4 ? 10 : 20);
                v = static_cast<float>(origin[a] + size[a] * (edge(rng) % (cells + 1)) / cells);
                const int step = pick(rng) % 3;
                v = step == 0 ? v : std::nextafter(v, step == 1 ? 1.0f : -1.0f);
            }
            e.position[a] = v;
        }
        if (r % 9973 == 5) {
            e.position[r % 3] = std::numeric_limits<float>::quiet_NaN();
        }
        e.energy_normal = static_cast<float>(std::pow(10.0, decade(rng)));
        e.pair = static_cast<std::uint8_t>(r % 5);
        b.events.push_back(e);
    }
    w.append_events(b);
    for (int f = 0; f <= 10; ++f) {
        schema::Frame fr;
        fr.time = f;
        for (int p = 0; p < 40; ++p) {
            fr.position.insert(fr.position.end(), {static_cast<float>(origin[0] + 0.01 * p), 0.0f,
                                                   static_cast<float>(0.002 * p)});
        }
        fr.velocity.assign(fr.position.size(), 0.0f);
        w.append_frame(fr);
    }
    w.close(10.0);
}

GridSpec cartesian(int n, std::optional<int> axial = std::nullopt, double tolerance = 0.0) {
    GridSpec s;
    s.n = n;
    s.axial = axial;
    s.tolerance = tolerance;
    return s;
}

std::vector<Grid> grids_of(const std::vector<GridSpec>& specs) {
    std::vector<Grid> grids;
    for (const auto& s : specs) {
        grids.emplace_back(s, kD, kL);
    }
    return grids;
}

struct Fixture {
    std::filesystem::path file;
    Fixture(const char* name, std::size_t n) {
        file = test::fresh_temp_dir(name) / "run.h5";
        write_cached_run(file, n);
    }
};

/// Accumulators of the file replay and of the cached replay with `threads` and `block_rows`.
std::pair<RegionAccumulator, RegionAccumulator>
replay_both(const std::filesystem::path& file, const CachedRun& run,
            const std::vector<GridSpec>& specs, const std::vector<TimeWindow>& windows,
            const char* pairs, unsigned threads, std::size_t block_rows) {
    const FileSource src = FileSource::open(file);
    const PairSelection sel(src.meta().pairs, pairs);
    RegionAccumulator file_acc(grids_of(specs), windows, sel, ParticleGroups(src.meta()));
    src.replay(file_acc);
    RegionAccumulator cached_acc(grids_of(specs), windows, sel, ParticleGroups(src.meta()));
    const std::uint64_t delivered =
        run.replay(cached_acc, FileSource::kDefaultBatchRows, threads, block_rows);
    CHECK(delivered == cached_acc.events_seen());
    return {std::move(file_acc), std::move(cached_acc)};
}

} // namespace

/// Both sums within (m - 1) 2^-53 sum(e) of the exact sum of a cell's m positive energies.
static void check_round_off(const RegionTotals& a, const RegionTotals& b) {
    CHECK(b.events == a.events);
    CHECK(b.outside_events == a.outside_events);
    for (std::size_t c = 0; c < a.energy.size(); ++c) {
        const double bound = 2.0 * static_cast<double>(a.events[c]) * 0x1p-53 * a.energy[c];
        CHECK(std::abs(b.energy[c] - a.energy[c]) <= bound);
    }
}

TEST_CASE("Cached replay equals the file replay bit for bit for one pair type", "[integration]") {
    const Fixture fx("cached-replay-exact", 60'000);
    const CachedRun run = CachedRun::load(fx.file);
    const std::vector<GridSpec> specs = {cartesian(10), cartesian(20), cartesian(7, 3),
                                         cartesian(37, std::nullopt, 0.001)};
    const std::vector<TimeWindow> windows = {{0.0, 10.0}, {1.3, 4.7}, {4.0, 9.99}};
    for (const char* pairs : {"abrasive-media", "media-wall"}) {
        for (const unsigned threads : {1u, 2u}) {
            auto [file_acc, cached_acc] =
                replay_both(fx.file, run, specs, windows, pairs, threads, CachedBinner::kBlockRows);
            for (std::size_t g = 0; g < specs.size(); ++g) {
                for (std::size_t w = 0; w < windows.size(); ++w) {
                    INFO("pairs " << pairs << ", threads " << threads << ", grid " << g
                                  << ", window " << w);
                    const RegionTotals a = file_acc.totals(g, w);
                    const RegionTotals b = cached_acc.totals(g, w);
                    CHECK(a.selected_events > 1000);
                    CHECK(a.outside_events > 0);
                    CHECK(b.events == a.events);
                    CHECK(b.energy == a.energy); // bit for bit
                    CHECK(b.outside_events == a.outside_events);
                    CHECK(b.outside_energy == a.outside_energy);
                    CHECK(b.occupancy == a.occupancy);
                    CHECK(b.frames == a.frames);
                }
            }
        }
    }
}

TEST_CASE("Cached replay of several pair types and of blocks: the file replay to round-off, "
          "the same for any thread count",
          "[integration]") {
    const Fixture fx("cached-replay-blocks", 50'000);
    const CachedRun run = CachedRun::load(fx.file);
    const std::vector<TimeWindow> windows = {{0.0, 10.0}, {2.05, 7.5}};
    CHECK(CachedBinner::cut_blocks(73, 1999)); // 6 x 6 x 2 cells + outside: cut
    CHECK_FALSE(CachedBinner::cut_blocks(300, 1999));
    struct Case {
        std::vector<GridSpec> specs;
        const char* pairs;
        std::size_t block_rows;
    };
    for (const Case& k : {Case{{cartesian(10), cartesian(20)}, "all", CachedBinner::kBlockRows},
                          Case{{cartesian(6), cartesian(4)}, "abrasive-media", 1999},
                          Case{{cartesian(6)}, "abrasive-abrasive,media-wall", 1999}}) {
        INFO("pairs " << k.pairs << ", block rows " << k.block_rows);
        auto [file_acc, one] =
            replay_both(fx.file, run, k.specs, windows, k.pairs, 1, k.block_rows);
        bool any_differs = false;
        for (std::size_t g = 0; g < k.specs.size(); ++g) {
            for (std::size_t w = 0; w < windows.size(); ++w) {
                check_round_off(file_acc.totals(g, w), one.totals(g, w));
                any_differs =
                    any_differs || one.totals(g, w).energy != file_acc.totals(g, w).energy;
            }
        }
        CHECK(any_differs); // the pieces did change the sum order somewhere
        for (const unsigned threads : {2u, 3u, 8u}) {
            auto [unused, many] =
                replay_both(fx.file, run, k.specs, windows, k.pairs, threads, k.block_rows);
            for (std::size_t g = 0; g < k.specs.size(); ++g) {
                for (std::size_t w = 0; w < windows.size(); ++w) {
                    CHECK(many.totals(g, w).energy == one.totals(g, w).energy);
                    CHECK(many.totals(g, w).events == one.totals(g, w).events);
                }
            }
        }
    }
}

TEST_CASE("Cached replay of blocks stored in spatial order: the file replay to round-off, "
          "the same for any thread count",
          "[integration]") {
    const Fixture fx("cached-replay-spatial", 50'000);
    // Blocks of 997 grouped rows in spatial order: about ten per pair type, each type's first and
    // last rows in file order.
    const CachedRun run = CachedRun::load(fx.file, 997);
    const CachedRun plain = CachedRun::load(fx.file, 0);
    const std::vector<GridSpec> specs = {cartesian(10), cartesian(20), cartesian(7, 3),
                                         cartesian(37, std::nullopt, 0.001)};
    // The whole run, a window cutting blocks, and one of 0.2 s (200 rows per type).
    const std::vector<TimeWindow> windows = {{0.0, 10.0}, {2.05, 7.5}, {3.0, 3.2}};
    for (const char* pairs : {"abrasive-media", "all"}) {
        for (const std::size_t block_rows :
             {CachedBinner::kBlockRows, std::size_t{997}, std::size_t{500}}) {
            INFO("pairs " << pairs << ", block rows " << block_rows);
            auto [file_acc, one] = replay_both(fx.file, run, specs, windows, pairs, 1, block_rows);
            bool any_differs = false;
            for (std::size_t g = 0; g < specs.size(); ++g) {
                for (std::size_t w = 0; w < windows.size(); ++w) {
                    INFO("grid " << g << ", window " << w);
                    const RegionTotals a = file_acc.totals(g, w);
                    const RegionTotals b = one.totals(g, w);
                    CHECK(a.selected_events > 100);
                    check_round_off(a, b);
                    CHECK(std::abs(b.outside_energy - a.outside_energy) <=
                          2.0 * static_cast<double>(a.outside_events) * 0x1p-53 * a.outside_energy);
                    CHECK(b.occupancy == a.occupancy);
                    CHECK(b.frames == a.frames);
                    any_differs = any_differs || b.energy != a.energy;
                }
            }
            CHECK(any_differs); // the spatial order did change the sum order somewhere
            for (const unsigned threads : {2u, 3u, 8u}) {
                auto [unused, many] =
                    replay_both(fx.file, run, specs, windows, pairs, threads, block_rows);
                for (std::size_t g = 0; g < specs.size(); ++g) {
                    for (std::size_t w = 0; w < windows.size(); ++w) {
                        CHECK(many.totals(g, w).energy == one.totals(g, w).energy);
                        CHECK(many.totals(g, w).events == one.totals(g, w).events);
                        CHECK(many.totals(g, w).outside_energy == one.totals(g, w).outside_energy);
                    }
                }
            }
        }
    }
    // Without the spatial order one pair type is the file replay bit for bit, as before.
    auto [file_acc, cached] =
        replay_both(fx.file, plain, specs, windows, "abrasive-media", 2, CachedBinner::kBlockRows);
    for (std::size_t g = 0; g < specs.size(); ++g) {
        for (std::size_t w = 0; w < windows.size(); ++w) {
            CHECK(cached.totals(g, w).energy == file_acc.totals(g, w).energy);
            CHECK(cached.totals(g, w).outside_energy == file_acc.totals(g, w).outside_energy);
        }
    }
}

TEST_CASE("Cache budget counts the position buckets and refuses a run that does not fit",
          "[integration]") {
    const Fixture fx("cached-replay-budget", 20'000);
    const std::size_t needed = CachedRun::bytes_needed(fx.file);
    CHECK(needed >= 20'000 * 39);
    CHECK(CachedRun::load(fx.file).bytes() <= needed);
    write_cached_run(fx.file.parent_path() / "small.h5", 100);
    QueryServiceOptions o;
    o.data_dir = fx.file.parent_path();
    o.cache_bytes = needed - 1;
    QueryService service(o);
    const json q = {{"op", "rrte"}, {"run", "run.h5"}, {"grid", {20}}};
    const json refused = service.handle_json(q.dump());
    CHECK(refused["ok"] == false);
    CHECK(refused["error"]["code"] == "too_large");
    const std::size_t mib = (needed + (std::size_t{1} << 20) - 1) / (std::size_t{1} << 20);
    CHECK_THAT(refused["error"]["message"].get<std::string>(),
               Catch::Contains("--cache-memory " + std::to_string(mib) + "MiB") &&
                   Catch::Contains("--cache-mib"));
    json small = q;
    small["run"] = "small.h5";
    const json answered = service.handle_json(small.dump());
    CHECK(answered["ok"] == true);
    CHECK(answered["result"]["events_scanned"] == 100);
    CHECK(service.handle_json(q.dump())["error"]["code"] == "too_large"); // still serving
    o.cache_bytes = needed;
    QueryService fits(o);
    CHECK(fits.handle_json(q.dump())["ok"] == true);
}

TEST_CASE("Default cache budget is half the physical memory", "[unit]") {
    // MemTotal from /proc/meminfo (kB), where the system has one.
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    double kib = 0.0;
    while (meminfo >> key) {
        if (key == "MemTotal:") {
            meminfo >> kib;
            break;
        }
    }
    const std::size_t budget = QueryServiceOptions::default_cache_bytes();
    CHECK(QueryServiceOptions{}.cache_bytes == budget);
    if (kib > 0.0) {
        CHECK(static_cast<double>(budget) == Approx(0.5 * kib * 1024.0).epsilon(1e-3));
    } else {
        CHECK(budget == std::size_t{2} << 30);
    }
}
