// file_sink_bench: sustained events/s through recorder::FileSink into an HDF5 file (batches of
// 4,096 by default), bytes per event on disk, and the producer-side cost per event (the time
// spent inside write_events: copy + queue, plus any backpressure wait). For reference it also
// times schema::RunFileWriter called directly on the same thread (no queue, no writer thread).
//
//   file_sink_bench [--events N (default 20,000,000)] [--batch B (4096)] [--ids]
//                   [--dir DIR (system temp dir)] [--queue-mib M (16)] [--rate R (0)]
//                   [--compression NAME (the default, compression.hpp)] [--from RUN.h5]
//                   [--flush-ms M (1000: FileSink's flush interval, and the direct writer's)]
//
// --from RUN.h5 writes the events, meta and frames of a real run instead of random ones (its
// first N events, in batches of B, repeated with shifted times when it holds fewer; a frame of
// the run every event_count / frame_count events): compression depends on the data.
//
// --rate R paces the producer at R events/s of wall time (0: as fast as possible), as a
// simulation would: then the writer keeps up and the producer cost is the copy alone.
//
// Events are random but realistic in range; a frame of 1,000 particles and a ledger row follow
// every 200,000 events. Wall time runs from begin_run to the return of end_run (the file closed,
// data in the page cache, no fsync). The file is removed afterwards.
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace drumbeat;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kParticles = 1000;
constexpr std::uint64_t kEventsPerFrame = 200000;

schema::RunMeta bench_meta() {
    schema::RunMeta meta;
    meta.run_id = "bench";
    meta.scene_json = "{}";
    meta.species = {{"media", "media", "steel", 0.012, 7800.0},
                    {"abrasive", "abrasive", "glass", 0.006, 2500.0}};
    meta.pairs = schema::PairTable({"media", "abrasive"});
    for (std::size_t k = 0; k < kParticles; ++k) {
        meta.particles.species.push_back(k % 8 == 0 ? 0 : 1);
        meta.particles.radius.push_back(k % 8 == 0 ? 0.006f : 0.003f);
    }
    return meta;
}

/// A template batch with times in [0, span); batch b is shifted by b·span.
schema::EventBatch template_batch(std::size_t n, bool ids, double span) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    schema::EventBatch b;
    for (std::size_t k = 0; k < n; ++k) {
        schema::CollisionEvent e{};
        e.time = span * static_cast<double>(k) / static_cast<double>(n);
        e.position[0] = 0.4f * u(rng) - 0.2f;
        e.position[1] = 0.4f * u(rng) - 0.2f;
        e.position[2] = 0.4f * u(rng);
        e.energy_normal = 1e-5f * u(rng);
        e.energy_tangential = 1e-6f * u(rng);
        e.energy_rolling = 1e-7f * u(rng);
        e.impact_speed = u(rng);
        e.pair = static_cast<std::uint8_t>(u(rng) * 4.99f);
        e.kind = u(rng) < 0.2f ? schema::EventKind::segment : schema::EventKind::closed;
        b.events.push_back(e);
        if (ids) {
            b.ids.push_back({static_cast<std::uint32_t>(k % kParticles), schema::kWallId});
        }
    }
    return b;
}

struct Result {
    double wall = 0;     ///< s, begin to closed
    double producer = 0; ///< s inside write_events / append_events
    double wait = 0;     ///< s of backpressure (FileSink only)
    std::uintmax_t bytes = 0;
};

/// The data written: batches cycled with times shifted by `span` per cycle, a frame every
/// `events_per_frame` events.
struct Source {
    std::vector<schema::EventBatch> batches;
    double span = 0;
    schema::Frame frame;
    std::uint64_t events_per_frame = kEventsPerFrame;
};

/// The first `events` events of a real run (ids if it has them), in batches of `batch`.
Source real_source(const std::filesystem::path& run, std::uint64_t events, std::size_t batch,
                   schema::RunMeta& meta) {
    const auto reader = schema::RunFileReader::open(run);
    meta = reader.meta();
    Source src;
    const std::uint64_t n = std::min(events, reader.event_count());
    for (std::uint64_t row = 0; row < n; row += batch) {
        schema::EventBatch b;
        reader.read_events(row, static_cast<std::size_t>(std::min<std::uint64_t>(batch, n - row)),
                           schema::event_columns::all, b);
        src.batches.push_back(std::move(b));
    }
    if (src.batches.empty()) {
        throw std::runtime_error("the run has no events");
    }
    src.span =
        src.batches.back().events.back().time - src.batches.front().events.front().time + 1e-6;
    src.frame = reader.frame_count() > 0 ? reader.read_frame(0) : schema::Frame{};
    if (reader.frame_count() == 0) {
        src.frame.position.assign(3 * meta.particles.size(), 0.1f);
        src.frame.velocity.assign(3 * meta.particles.size(), -0.5f);
    }
    src.events_per_frame = std::max<std::uint64_t>(
        1, reader.event_count() / std::max<std::uint64_t>(1, reader.frame_count()));
    return src;
}

template <class Write, class Frame>
void drive(std::uint64_t events, const Source& src, double rate, double& producer, Write&& write,
           Frame&& frame) {
    const auto start = Clock::now();
    schema::Frame f = src.frame;
    std::uint64_t written = 0;
    schema::EventBatch batch;
    for (std::uint64_t b = 0; written < events; ++b) {
        const schema::EventBatch& tmpl = src.batches[b % src.batches.size()];
        batch = tmpl;
        const double shift = static_cast<double>(b / src.batches.size()) * src.span;
        for (std::size_t k = 0; k < batch.size() && shift > 0; ++k) { // (not timed)
            batch.events[k].time = tmpl.events[k].time + shift;
        }
        const auto t0 = Clock::now();
        write(batch);
        producer += std::chrono::duration<double>(Clock::now() - t0).count();
        const std::uint64_t before = written;
        written += batch.size();
        if (written / src.events_per_frame != before / src.events_per_frame) {
            f.time = batch.events.back().time;
            frame(f);
        }
        if (rate > 0) { // paced like a simulation: the writer keeps up
            std::this_thread::sleep_until(
                start + std::chrono::duration<double>(static_cast<double>(written) / rate));
        }
    }
}

} // namespace

int main(int argc, char** argv) {
    std::uint64_t events = 20'000'000;
    std::size_t batch = 4096;
    bool ids = false;
    std::filesystem::path dir = std::filesystem::temp_directory_path();
    std::size_t queue_mib = 16;
    long flush_ms = 1000;
    double rate = 0;
    schema::Compression compression = schema::kDefaultCompression;
    std::filesystem::path from;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--ids") {
            ids = true;
        } else if (k + 1 < argc && a == "--events") {
            events = std::strtoull(argv[++k], nullptr, 10);
        } else if (k + 1 < argc && a == "--batch") {
            batch = std::strtoull(argv[++k], nullptr, 10);
        } else if (k + 1 < argc && a == "--dir") {
            dir = argv[++k];
        } else if (k + 1 < argc && a == "--rate") {
            rate = std::strtod(argv[++k], nullptr);
        } else if (k + 1 < argc && a == "--compression") {
            const auto c = schema::parse_compression(argv[++k]);
            if (!c || !schema::compression_unavailable(*c).empty()) {
                fmt::print(stderr, "file_sink_bench: --compression {}: {}\n", argv[k],
                           schema::compression_problem(argv[k]));
                return 2;
            }
            compression = *c;
        } else if (k + 1 < argc && a == "--from") {
            from = argv[++k];
        } else if (k + 1 < argc && a == "--queue-mib") {
            queue_mib = std::strtoull(argv[++k], nullptr, 10);
        } else if (k + 1 < argc && a == "--flush-ms") {
            flush_ms = std::max(1L, std::strtol(argv[++k], nullptr, 10));
        } else {
            fmt::print(stderr, "usage: file_sink_bench [--events N] [--batch B] [--ids] "
                               "[--dir DIR] [--queue-mib M] [--rate R] [--compression NAME] "
                               "[--from RUN.h5] [--flush-ms M]\n");
            return 2;
        }
    }
    schema::RunMeta meta = bench_meta();
    Source src;
    if (from.empty()) {
        src.span = 1e-6 * static_cast<double>(batch);
        src.batches.push_back(template_batch(batch, ids, src.span));
        src.frame.position.assign(3 * kParticles, 0.1f);
        src.frame.velocity.assign(3 * kParticles, -0.5f);
    } else {
        src = real_source(from, events, batch, meta);
        ids = src.batches.front().has_ids();
    }
    schema::RunFileWriterOptions writer_options;
    writer_options.compression = compression;
    const auto path = dir / fmt::format("file_sink_bench_{}.h5", ::getpid());

    // 1. FileSink: producer on this thread, HDF5 on the writer thread.
    Result sink_r;
    {
        recorder::FileSinkOptions options;
        options.queue_bytes = queue_mib << 20;
        options.write_xdmf = false;
        options.writer = writer_options;
        options.flush_interval = std::chrono::milliseconds(flush_ms);
        const auto t0 = Clock::now();
        recorder::FileSink sink(path, options);
        sink.begin_run(meta);
        drive(
            events, src, rate, sink_r.producer,
            [&](const schema::EventBatch& b) { sink.write_events(b); },
            [&](const schema::Frame& f) {
                sink.write_frame(f);
                schema::LedgerRecord row{};
                row.time = f.time;
                sink.write_ledger(row);
            });
        sink.end_run({});
        sink_r.wall = std::chrono::duration<double>(Clock::now() - t0).count();
        sink_r.wait = sink.producer_wait_seconds();
        sink_r.bytes = std::filesystem::file_size(path);
    }
    std::filesystem::remove(path);

    // 2. RunFileWriter directly (reference: what one thread does without the sink).
    Result direct;
    {
        const auto t0 = Clock::now();
        auto writer = schema::RunFileWriter::create(path, meta, writer_options);
        auto last_flush = Clock::now();
        drive(
            events, src, rate, direct.producer,
            [&](const schema::EventBatch& b) {
                writer.append_events(b);
                if (Clock::now() - last_flush >= std::chrono::milliseconds(flush_ms)) {
                    writer.flush();
                    last_flush = Clock::now();
                }
            },
            [&](const schema::Frame& f) {
                writer.append_frame(f);
                schema::LedgerRecord row{};
                row.time = f.time;
                writer.append_ledger(row);
            });
        writer.close();
        direct.wall = std::chrono::duration<double>(Clock::now() - t0).count();
        direct.bytes = std::filesystem::file_size(path);
    }
    std::filesystem::remove(path);

    const auto n = static_cast<double>(events);
    fmt::print("file_sink_bench: {} events ({}) in batches of {}, {} ids, compression {}, "
               "queue {} MiB, rate {}, file in {}\n",
               events, from.empty() ? std::string("random") : from.string(), batch,
               ids ? "with" : "without", schema::compression_name(compression), queue_mib,
               rate > 0 ? fmt::format("{:g} events/s", rate) : std::string("unlimited"),
               dir.string());
    fmt::print("FileSink:      {:6.2f} M events/s sustained ({:.3f} s), {:.2f} bytes/event on "
               "disk\n",
               n / sink_r.wall * 1e-6, sink_r.wall, static_cast<double>(sink_r.bytes) / n);
    fmt::print("  producer:    {:6.2f} ns/event inside write_events ({:.3f} s), of which "
               "backpressure wait {:.3f} s\n",
               sink_r.producer / n * 1e9, sink_r.producer, sink_r.wait);
    fmt::print("  producer without waits: {:.2f} ns/event (copy + queue)\n",
               (sink_r.producer - sink_r.wait) / n * 1e9);
    fmt::print("RunFileWriter: {:6.2f} M events/s on one thread ({:.3f} s), {:.2f} bytes/event, "
               "{:.2f} ns/event inside append_events (+ flush)\n",
               n / direct.wall * 1e-6, direct.wall, static_cast<double>(direct.bytes) / n,
               direct.producer / n * 1e9);
    return 0;
}
