// analyze_bench [EVENTS] [FILE] [REPEATS] [THREADS] [T1] [BATCH_ROWS]: end-to-end throughput of
// `drumbeat-analyze rrte` (file replay through the time index + RegionAccumulator + compute_rrte)
// on a synthetic run of EVENTS events (default 10,000,000) written to FILE (default
// $TMPDIR/drumbeat-analyze-bench.h5, removed at the end; an existing FILE with EVENTS events is
// reused). Prints the median over REPEATS (default 5) runs of wall and CPU events/s for: reading
// the analysis columns as 40-byte records, as column batches through H5Dread and as whole chunks
// decoded outside HDF5 (the replay's read, RunFileReader::read_column_rows), one grid 20, and
// three grids (10, 20, 37) in one pass, each serially and with THREADS threads (FileSource::replay;
// default 0: every core), over the run's span or, with T1 (> 0), over [start, T1), in batches of
// BATCH_ROWS rows (default FileSource::kDefaultBatchRows). Runs from the page
// cache (the file was just written or read). With FILE a real run (EVENTS its event count), the
// grids span its drum (/meta drum_diameter, drum_length).
#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/schema/run_file_writer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <random>
#include <string>
#include <thread>
#include <vector>

using namespace drumbeat;

namespace {

constexpr double kD = 0.2;
constexpr double kL = 0.1;

schema::RunMeta bench_meta() {
    schema::RunMeta meta;
    meta.run_id = "bench";
    meta.scene_json = R"({"name": "analyze-bench"})";
    meta.drum_diameter = kD;
    meta.drum_length = kL;
    meta.frame_interval = 0.1;
    meta.species = {{"media", "media", "steel", 0.006, 7800.0},
                    {"abrasive", "abrasive", "glass", 0.003, 2500.0}};
    meta.pairs = schema::PairTable({"media", "abrasive"});
    for (int k = 0; k < 1000; ++k) {
        meta.particles.species.push_back(k % 2 == 0 ? 0 : 1);
        meta.particles.radius.push_back(k % 2 == 0 ? 0.003f : 0.0015f);
    }
    return meta;
}

void write_file(const std::filesystem::path& path, std::uint64_t events) {
    auto w = schema::RunFileWriter::create(path, bench_meta());
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const double duration = 10.0;
    schema::EventBatch b;
    for (std::uint64_t k = 0; k < events; ++k) {
        schema::CollisionEvent e{};
        e.time = duration * static_cast<double>(k) / static_cast<double>(events);
        const float r = 0.1f * std::sqrt(u(rng));
        const float th = 6.2831853f * u(rng);
        e.position[0] = r * std::cos(th);
        e.position[1] = r * std::sin(th);
        e.position[2] = 0.1f * u(rng);
        e.energy_normal = 1e-6f * u(rng);
        e.pair = static_cast<std::uint8_t>(rng() % 5);
        b.events.push_back(e);
        if (b.size() == 65536) {
            w.append_events(b);
            b.clear();
        }
    }
    w.append_events(b);
    std::mt19937 prng(9);
    for (int f = 0; f <= 100; ++f) {
        schema::Frame fr;
        fr.time = 0.1 * f;
        for (int p = 0; p < 1000; ++p) {
            const float r = 0.09f * std::sqrt(u(prng));
            const float th = 6.2831853f * u(prng);
            fr.position.insert(fr.position.end(),
                               {r * std::cos(th), r * std::sin(th), 0.1f * u(prng)});
        }
        fr.velocity.assign(fr.position.size(), 0.0f);
        w.append_frame(fr);
    }
    w.close(duration);
}

struct Timing {
    double wall;
    double cpu;
};

template <typename F>
Timing timed(F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    f();
    return {std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
            static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC};
}

/// Median of `repeats` timings of f (by wall time).
template <typename F>
Timing median_of(int repeats, F&& f) {
    std::vector<Timing> t;
    for (int k = 0; k < repeats; ++k) {
        t.push_back(timed(f));
    }
    std::sort(t.begin(), t.end(), [](const Timing& a, const Timing& b) { return a.wall < b.wall; });
    return t[t.size() / 2];
}

void report(const char* what, std::uint64_t n, Timing t) {
    fmt::print("{:<34} {:>7.3f} s wall {:>7.3f} s cpu  {:>7.1f} M events/s wall {:>7.1f} M/s cpu\n",
               what, t.wall, t.cpu, n / t.wall * 1e-6, n / t.cpu * 1e-6);
}

std::size_t g_batch_rows = analyzer::FileSource::kDefaultBatchRows;

void rrte_pass(const analyzer::FileSource& src, const std::vector<int>& ns, unsigned threads,
               analyzer::TimeWindow span) {
    std::vector<analyzer::Grid> grids;
    const double d = src.meta().drum_diameter > 0 ? src.meta().drum_diameter : kD;
    const double l = src.meta().drum_length > 0 ? src.meta().drum_length : kL;
    for (const int n : ns) {
        analyzer::GridSpec s;
        s.n = n;
        grids.emplace_back(s, d, l);
    }
    const analyzer::PairSelection pairs(src.meta().pairs, "abrasive-media");
    const analyzer::ParticleGroups groups(src.meta());
    analyzer::RegionAccumulator acc(grids, {span}, pairs, groups);
    src.replay(acc, g_batch_rows, threads);
    double total = 0.0;
    for (std::size_t g = 0; g < grids.size(); ++g) {
        const auto r = analyzer::compute_rrte(acc.totals(g, 0), acc.grids()[g], pairs.names(),
                                              groups.counted_total(), {});
        total += r.energy;
    }
    if (!(total > 0.0)) {
        throw std::runtime_error("no energy accumulated");
    }
}

} // namespace

int main(int argc, char** argv) {
    try {
        const std::uint64_t events = argc > 1 ? std::stoull(argv[1]) : 10'000'000ull;
        const std::filesystem::path path =
            argc > 2 ? std::filesystem::path(argv[2])
                     : std::filesystem::temp_directory_path() / "drumbeat-analyze-bench.h5";
        const int repeats = argc > 3 ? std::max(1, std::stoi(argv[3])) : 5;
        const bool reuse = argc > 2 && std::filesystem::exists(path) &&
                           schema::RunFileReader::open(path).event_count() == events;
        if (!reuse) {
            report("write (RunFileWriter)", events, timed([&] { write_file(path, events); }));
        }
        fmt::print("file {:.1f} MiB, {:.1f} B/event\n",
                   static_cast<double>(std::filesystem::file_size(path)) / (1 << 20),
                   static_cast<double>(std::filesystem::file_size(path)) /
                       static_cast<double>(events));
        const auto src = analyzer::FileSource::open(path);
        analyzer::TimeWindow span = src.span();
        if (argc > 5 && std::stod(argv[5]) > 0.0) {
            span.t1 = std::stod(argv[5]);
        }
        if (argc > 6) {
            g_batch_rows = std::max<std::size_t>(1, std::stoull(argv[6]));
        }
        const std::uint64_t rows = src.reader().first_row_at_or_after(span.t1) -
                                   src.reader().first_row_at_or_after(span.t0);
        fmt::print("median of {} runs\n", repeats);
        std::uint64_t n = 0;
        std::uint64_t m = 0;
        report("read analysis columns as records", rows, median_of(repeats, [&] {
                   n = src.for_each_event_batch({span}, [](const schema::EventBatch&) {});
               }));
        report("read analysis columns as columns", rows, median_of(repeats, [&] {
                   m = src.reader().for_each_column_batch(span.t0, span.t1,
                                                          analyzer::FileSource::kDefaultBatchRows,
                                                          [](const schema::EventColumnBatch&) {});
               }));
        std::uint64_t c = 0;
        report("read whole chunks (read_column_rows)", rows, median_of(repeats, [&] {
                   c = 0;
                   schema::ColumnReadBuffers buffers;
                   schema::EventColumnBatch batch;
                   const std::uint64_t r0 = src.reader().first_row_at_or_after(span.t0);
                   const std::uint64_t r1 = src.reader().first_row_at_or_after(span.t1);
                   for (std::uint64_t r = r0; r < r1; r += g_batch_rows) {
                       const auto k =
                           static_cast<std::size_t>(std::min<std::uint64_t>(g_batch_rows, r1 - r));
                       src.reader().read_column_rows(r, k, batch, buffers);
                       c += k;
                   }
               }));
        const unsigned threads = argc > 4 ? static_cast<unsigned>(std::stoul(argv[4])) : 0;
        const unsigned all =
            threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads;
        report("rrte end to end, grid 20", rows,
               median_of(repeats, [&] { rrte_pass(src, {20}, 1, span); }));
        report("rrte end to end, grids 10,20,37", rows, median_of(repeats, [&] {
                   rrte_pass(src, {10, 20, 37}, 1, span);
               }));
        const std::string one = fmt::format("rrte grid 20, {} threads", all);
        const std::string three = fmt::format("rrte grids 10,20,37, {} threads", all);
        report(one.c_str(), rows, median_of(repeats, [&] { rrte_pass(src, {20}, all, span); }));
        report(three.c_str(), rows, median_of(repeats, [&] {
                   rrte_pass(src, {10, 20, 37}, all, span);
               }));
        if (n != rows || m != rows || c != rows) {
            throw std::runtime_error("read " + std::to_string(n) + " / " + std::to_string(m) +
                                     " events");
        }
        if (argc <= 2) {
            std::filesystem::remove(path);
        }
        return 0;
    } catch (const std::exception& e) {
        fmt::print(stderr, "analyze_bench: {}\n", e.what());
        return 1;
    }
}
