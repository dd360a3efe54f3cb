// fake_run FILE [options] — writes the synthetic run of tests/recorder/synthetic_run.hpp through
// recorder::FileSink at a steady rate, until --events N are written or a signal arrives. For the
// crash tests (tests/scripts/recorder_crash.cmake).
//
//   --events N            stop after N events (default: run until a signal)
//   --rate R              events per second of wall time (default 2e6; 0 = as fast as possible)
//   --batch B             events per batch (default 4096)
//   --events-per-frame E  a frame + ledger row after every E events (default 20000)
//   --particles P         particles per frame (default 64)
//   --flush-ms M          the sink's flush interval (default 1000)
//   --flush-every N       flush explicitly (FileSink::flush) after every N events, at the end of a
//                         batch, printing "flushing events=E" before and "flushed events=E" after;
//                         the sink's own interval is then an hour (it never flushes by itself)
//   --seed S              seed of the synthetic run (default 1)
//   --ids                 write particle ids
//   --fsize-limit BYTES   limit the file size (RLIMIT_FSIZE, SIGXFSZ ignored) after begin_run
//
// Prints one line per flush on stdout ("flush K events=E frames=F ledger=L t=T"), then at the end
// "fake_run: finished: ..." or, on SIGINT/SIGTERM, "fake_run: stopped by SIGTERM at t = T s after
// E events, F frames, L ledger rows; file closed with complete = 0". Exit: 0 finished, 128+signal
// when stopped by a signal, 2 unwritable file, 1 other error.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/schema/error.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <sys/resource.h>
#include <thread>

using namespace drumbeat;

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
    g_signal = sig;
}

struct Options {
    std::string path;
    std::uint64_t events = 0; // 0: until a signal
    double rate = 2e6;
    std::size_t batch = 4096;
    std::uint64_t events_per_frame = 20000;
    std::size_t particles = 64;
    long flush_ms = 1000;
    std::uint64_t flush_every = 0;
    std::uint64_t seed = 1;
    bool ids = false;
    unsigned long long fsize_limit = 0;
};

Options parse(int argc, char** argv) {
    Options o;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        const auto value = [&]() -> const char* {
            if (k + 1 >= argc) {
                std::fprintf(stderr, "fake_run: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++k];
        };
        if (a == "--events") {
            o.events = std::strtoull(value(), nullptr, 10);
        } else if (a == "--rate") {
            o.rate = std::strtod(value(), nullptr);
        } else if (a == "--batch") {
            o.batch = std::strtoull(value(), nullptr, 10);
        } else if (a == "--events-per-frame") {
            o.events_per_frame = std::strtoull(value(), nullptr, 10);
        } else if (a == "--particles") {
            o.particles = std::strtoull(value(), nullptr, 10);
        } else if (a == "--flush-ms") {
            o.flush_ms = std::strtol(value(), nullptr, 10);
        } else if (a == "--flush-every") {
            o.flush_every = std::strtoull(value(), nullptr, 10);
        } else if (a == "--seed") {
            o.seed = std::strtoull(value(), nullptr, 10);
        } else if (a == "--ids") {
            o.ids = true;
        } else if (a == "--fsize-limit") {
            o.fsize_limit = std::strtoull(value(), nullptr, 10);
        } else if (o.path.empty() && a[0] != '-') {
            o.path = a;
        } else {
            std::fprintf(stderr, "fake_run: unknown argument '%s'\n", a.c_str());
            std::exit(2);
        }
    }
    if (o.path.empty() || o.batch == 0 || o.events_per_frame == 0) {
        std::fprintf(stderr, "usage: fake_run FILE [--events N] [--rate R] [--batch B] ...\n");
        std::exit(2);
    }
    return o;
}

} // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);

    recorder::FileSinkOptions options;
    options.flush_interval = std::chrono::milliseconds(o.flush_every > 0 ? 3600000 : o.flush_ms);
    options.on_flush = [](const recorder::FileSinkFlushInfo& f) {
        std::printf("flush %llu events=%llu frames=%llu ledger=%llu t=%.9g\n",
                    static_cast<unsigned long long>(f.flush_number),
                    static_cast<unsigned long long>(f.events),
                    static_cast<unsigned long long>(f.frames),
                    static_cast<unsigned long long>(f.ledger_rows), f.last_event_time);
        std::fflush(stdout);
    };
    auto sink = std::make_unique<recorder::FileSink>(o.path, options);
    const auto particles = static_cast<std::uint32_t>(o.particles);
    try {
        sink->begin_run(test::synthetic_meta(o.seed, o.particles));
    } catch (const Error& e) {
        std::fprintf(stderr, "fake_run: error: %s\n", e.what());
        return 2;
    }
    if (o.fsize_limit > 0) {
        std::signal(SIGXFSZ, SIG_IGN);
        rlimit limit{o.fsize_limit, o.fsize_limit};
        setrlimit(RLIMIT_FSIZE, &limit);
    }
    std::printf("fake_run: started %s\n", o.path.c_str());
    std::fflush(stdout);

    std::uint64_t next = 0;
    std::uint64_t next_flush = o.flush_every;
    std::uint64_t frames = 0;
    double t = 0;
    const auto start = std::chrono::steady_clock::now();
    try {
        while ((o.events == 0 || next < o.events) && g_signal == 0) {
            std::size_t n = o.batch;
            if (o.events > 0) {
                n = static_cast<std::size_t>(std::min<std::uint64_t>(n, o.events - next));
            }
            // Stop each batch at the next frame boundary so frames follow their events.
            const std::uint64_t boundary = (next / o.events_per_frame + 1) * o.events_per_frame;
            n = static_cast<std::size_t>(std::min<std::uint64_t>(n, boundary - next));
            const schema::EventBatch batch =
                test::synthetic_batch(o.seed, next, n, o.ids, particles);
            sink->write_events(batch);
            next += n;
            t = batch.events.back().time;
            if (next == boundary) {
                sink->write_frame(test::synthetic_frame(o.seed, frames, t, o.particles));
                sink->write_ledger(test::synthetic_ledger(o.seed, frames, t));
                ++frames;
            }
            if (o.flush_every > 0 && next >= next_flush) {
                std::printf("flushing events=%llu\n", static_cast<unsigned long long>(next));
                std::fflush(stdout);
                sink->flush();
                std::printf("flushed events=%llu\n", static_cast<unsigned long long>(next));
                std::fflush(stdout);
                next_flush = next + o.flush_every;
            }
            if (o.rate > 0) {
                std::this_thread::sleep_until(
                    start + std::chrono::duration<double>(static_cast<double>(next) / o.rate));
            }
        }
        recorder::RunStatus status;
        status.end_time = t;
        status.events = next;
        status.frames = frames;
        status.ledger_rows = frames;
        if (g_signal != 0) {
            const char* name = g_signal == SIGINT ? "SIGINT" : "SIGTERM";
            status.complete = false;
            status.reason = std::string("stopped by ") + name;
            sink->end_run(status);
            std::printf("fake_run: stopped by %s at t = %.9g s after %llu events, %llu frames, "
                        "%llu ledger rows; file closed with complete = 0\n",
                        name, t, static_cast<unsigned long long>(next),
                        static_cast<unsigned long long>(frames),
                        static_cast<unsigned long long>(frames));
            return 128 + g_signal;
        }
        sink->end_run(status);
        std::printf("fake_run: finished: %llu events, %llu frames, %llu ledger rows, t = %.9g s; "
                    "file closed with complete = 1\n",
                    static_cast<unsigned long long>(next), static_cast<unsigned long long>(frames),
                    static_cast<unsigned long long>(frames), t);
        return 0;
    } catch (const Error& e) {
        std::fprintf(stderr, "fake_run: error after %llu events: %s\n",
                     static_cast<unsigned long long>(next), e.what());
        // After a failed write (ENOSPC) HDF5 1.10.8 keeps the file whose H5Fclose failed in its
        // id table, and its atexit handler then crashes closing it again (SIGSEGV in
        // H5F__close_cb). The sink has already closed what it could: leave without atexit.
        sink.reset(); // drains and closes (complete = 0) as far as the file allows
        std::fflush(nullptr);
        std::_Exit(1);
    }
}
