// cached_replay_bench FILE [REPEATS] [THREADS] [BLOCK_ROWS] [SORT_ROWS]: the query service's replay
// of a cached run (CachedRun::replay: what `drumbeat-analyze serve` does for a repeated rrte query)
// without the service around it. Loads FILE (a run file) once, prints the load time and the
// cache's bytes per event, then the median over REPEATS (default 5) of wall and CPU time and
// events/s for grids 20, 10, 37, 40 one at a time, grids 10 + 20 + 37 in one query, and grid 20
// on the middle fifth of the run, the service's default pairs (abrasive-media), and grid 20 over
// every pair type, on THREADS threads (default 0: every core) with
// blocks of BLOCK_ROWS rows (default CachedBinner::kBlockRows), the run loaded with blocks of
// SORT_ROWS rows in spatial order (default CachedRun::kSortRows; 0: none).
#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/cached_run.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fmt/format.h>
#include <string>
#include <vector>

using namespace drumbeat;
using namespace drumbeat::analyzer;

namespace {

double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        fmt::print(
            stderr,
            "usage: cached_replay_bench FILE [REPEATS] [THREADS] [BLOCK_ROWS] [SORT_ROWS]\n");
        return 2;
    }
    const int repeats = argc > 2 ? std::max(1, std::stoi(argv[2])) : 5;
    const auto threads = static_cast<unsigned>(argc > 3 ? std::stoi(argv[3]) : 0);
    const std::size_t block_rows = argc > 4 ? std::stoull(argv[4]) : CachedBinner::kBlockRows;
    const std::size_t sort_rows = argc > 5 ? std::stoull(argv[5]) : CachedRun::kSortRows;
    const auto t0 = std::chrono::steady_clock::now();
    const CachedRun run = CachedRun::load(argv[1], sort_rows);
    const double load_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto n = static_cast<double>(run.event_count());
    fmt::print("{}: {} events, loaded in {:.2f} s, {:.1f} bytes per event in the cache; threads "
               "{}, block rows {}, sort rows {}, median of {}\n",
               argv[1], run.event_count(), load_s, static_cast<double>(run.bytes()) / n, threads,
               block_rows, sort_rows, repeats);
    const schema::RunMeta& meta = run.meta();
    const PairSelection media(meta.pairs, default_pairs(meta));
    const PairSelection all(meta.pairs, "all");
    const TimeWindow span = run.span();
    const TimeWindow middle{span.t0 + 0.4 * (span.t1 - span.t0),
                            span.t0 + 0.6 * (span.t1 - span.t0)};
    const auto bench = [&](const std::string& name, const std::vector<int>& ns,
                           const TimeWindow& window, const PairSelection& pairs) {
        std::vector<std::pair<double, double>> times;
        std::uint64_t events = 0;
        for (int r = 0; r < repeats; ++r) {
            std::vector<Grid> grids;
            for (const int g : ns) {
                GridSpec s;
                s.n = g;
                grids.emplace_back(s, meta.drum_diameter, meta.drum_length);
            }
            RegionAccumulator acc(grids, {window}, pairs, ParticleGroups(meta));
            const auto w0 = std::chrono::steady_clock::now();
            const double c0 = cpu_seconds();
            events = run.replay(acc, 65536, threads, block_rows);
            times.emplace_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count(),
                cpu_seconds() - c0);
        }
        std::sort(times.begin(), times.end());
        const auto [wall, cpu] = times[times.size() / 2];
        fmt::print("  {:28s} {:.4f} s wall ({:.1f} M events/s), {:.4f} s CPU ({:.2f} ns CPU per "
                   "event in the window and grid)\n",
                   name, wall, 1e-6 * static_cast<double>(events) / wall, cpu,
                   1e9 * cpu / static_cast<double>(events) / static_cast<double>(ns.size()));
    };
    bench("grid 20", {20}, span, media);
    bench("grid 10", {10}, span, media);
    bench("grid 37", {37}, span, media);
    bench("grid 40", {40}, span, media);
    bench("grids 10, 20, 37", {10, 20, 37}, span, media);
    bench("grid 20, middle fifth", {20}, middle, media);
    bench("grid 20, every pair type", {20}, span, all);
    return 0;
}
