/// drumbeat-sim SCENE.json [--out RUN.h5] [--stream ENDPOINT] [--duration S] [--set KEY=VALUE]...
///              [--check] [--from RUN.h5 [--at T]]                              (docs/DESIGN.md §7)
/// drumbeat-sim --resume RUN.h5 [--duration S] [--threads N]       (docs/USER_GUIDE.md, resume)
/// --check loads the scene (with overrides), prints the derived figures and exits 0.
/// Without --check it fills and settles the drum, rotates it for the duration and writes the run
/// to the sinks (run_job.hpp).
/// Exit codes: 0 success, 2 bad input (one line "drumbeat-sim: error: <file>: <pointer>: <message>"
/// on stderr first), 3 stopped by the stability guard, 1 anything else (including a stop by
/// SIGINT/SIGTERM, after which everything up to the stop is written).
#include "check_report.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "rank_group.hpp"
#include "run_job.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

using drumbeat::schema::Scene;
using drumbeat::schema::SceneFigures;

struct Options {
    std::string scene;
    std::string out;
    std::vector<std::string> streams;
    std::optional<double> duration;
    std::vector<std::string> overrides;
    std::optional<double> impact_speed;
    bool check = false;
    unsigned sort_every = drumbeat::sim::SimulationOptions{}.sort_every_rebuilds;
    int threads = drumbeat::sim::SimulationOptions{}.threads;
    std::string balance = "fixed";
    bool allow_remote = false;
    std::string resume; ///< --resume RUN.h5
    std::string from;   ///< --from RUN.h5
    std::optional<double> at;
    double progress_every = drumbeat::sim::app::RunOptions{}.progress_every;
};

/// The memory a run may use: physical memory (sysconf), or the cgroup's limit
/// (/sys/fs/cgroup/memory.max) when that is lower.
double machine_memory_bytes() {
    double bytes = std::numeric_limits<double>::infinity();
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    const long page_size = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && page_size > 0) {
        bytes = static_cast<double>(pages) * static_cast<double>(page_size);
    }
    std::ifstream in("/sys/fs/cgroup/memory.max");
    std::string limit;
    if (in >> limit && !limit.empty() &&
        std::all_of(limit.begin(), limit.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        bytes = std::min(bytes, std::stod(limit));
    }
    return bytes;
}

/// "drumbeat-sim: error: <file>: <pointer>: <message>" from a ConfigError whose message starts
/// with its source name (SceneLoader's convention).
std::string config_line(const drumbeat::ConfigError& e, const std::string& file) {
    std::string msg = e.what();
    const std::string& ptr = e.pointer();
    if (!ptr.empty() && msg.rfind(ptr + ": ", 0) == 0) {
        msg.erase(0, ptr.size() + 2);
    }
    if (msg.rfind(file + ": ", 0) == 0) {
        msg.erase(0, file.size() + 2);
    }
    if (ptr.empty()) {
        return fmt::format("drumbeat-sim: error: {}: {}", file, msg);
    }
    return fmt::format("drumbeat-sim: error: {}: {}: {}", file, ptr, msg);
}

int run(const Options& o, drumbeat::sim::app::RankGroup& ranks) {
    drumbeat::sim::app::RunOptions run;
    drumbeat::sim::app::RunSource source;
    run.sort_every = o.sort_every;
    run.threads = o.threads;
    run.threads_given = o.threads > 0;
    run.balance_by_time = o.balance == "time";
    run.allow_remote = o.allow_remote;
    run.progress_every = o.progress_every;
    run.ranks = &ranks;
    if (!o.resume.empty()) {
        Scene scene;
        source = drumbeat::sim::app::open_resume(o.resume, o.duration, scene, ranks.size() > 1);
        run.scene_file = o.resume;
        run.out = o.resume;
        run.start = drumbeat::sim::app::RunOptions::Start::resume;
        run.source = &source;
        return drumbeat::sim::app::run_job(run, scene);
    }
    std::vector<std::string> overrides = o.overrides;
    if (o.duration) {
        overrides.push_back(fmt::format("time.duration={}", *o.duration));
    }
    const Scene scene = drumbeat::schema::SceneLoader::load_file(o.scene, overrides);
    // Particle and step limits are checked here (ConfigError), the memory before anything of
    // the run is allocated: --check refuses what the run would refuse.
    const SceneFigures figures(scene, o.impact_speed);
    figures.check_memory(machine_memory_bytes());
    if (o.check) {
        if (ranks.root()) { // under mpirun: one report, not one per rank
            drumbeat::sim::app::print_check(o.scene, scene, figures);
        }
        return 0;
    }
    run.scene_file = o.scene;
    run.out = o.out;
    run.streams = o.streams;
    if (!o.from.empty()) {
        source = drumbeat::sim::app::open_branch(o.from, o.at, scene, ranks.size() > 1);
        run.start = drumbeat::sim::app::RunOptions::Start::branch;
        run.source = &source;
        if (ranks.root()) {
            fmt::print(stderr,
                       "drumbeat-sim: the branch starts from the checkpoint at t = {:.6g} s "
                       "of {}\n",
                       source.checkpoint.time, o.from);
        }
    }
    return drumbeat::sim::app::run_job(run, scene);
}

} // namespace

int main(int argc, char** argv) {
    // Under an MPI launcher every rank runs this main; the others' lines are left to rank 0.
    drumbeat::sim::app::RankGroup ranks(argc, argv);
    // Bad input is the same on every rank: rank 0 alone says so (the others write to a stream
    // without a buffer, which discards).
    std::ostream discard(nullptr);
    std::ostream& err = ranks.root() ? std::cerr : discard;
    CLI::App app{"drumbeat-sim: DEM rotating drum with an event log of collision energies"};
    Options o;
    app.add_option("scene", o.scene, "scene file (JSON, docs/SCENE_FORMAT.md); none with --resume");
    app.add_option("--resume", o.resume,
                   "continue the run in RUN.h5 from its latest checkpoint, in the same file "
                   "(what was written after the checkpoint is dropped); with --duration, to "
                   "that duration");
    app.add_option("--from", o.from,
                   "start a new run (the scene's settings) from a checkpoint of RUN.h5 "
                   "instead of a fill: the same particles, other speed, friction, duration, "
                   "output");
    app.add_option("--at", o.at, "with --from: the latest checkpoint at or before T (s)");
    app.add_option("--out", o.out, "HDF5 run file to write");
    app.add_option("--stream", o.streams, "ZeroMQ endpoint to stream events to (repeatable)");
    app.add_flag("--allow-remote", o.allow_remote,
                 "let a --stream pub:ENDPOINT bind an address reachable from other machines "
                 "(default: loopback and ipc only)");
    app.add_option("--duration", o.duration, "override time.duration (s)");
    app.add_option("--set", o.overrides, "override a scene key: KEY=VALUE (repeatable)");
    app.add_option("--impact-speed", o.impact_speed,
                   "impact speed for --check contact figures (m/s; default max(wD/2, 1))");
    app.add_flag("--check", o.check, "validate the scene, print derived figures, exit");
    app.add_option("--sort-every", o.sort_every,
                   fmt::format("re-sort the particles in space every N neighbour-list rebuilds "
                               "for memory locality (default {}; 0 = never; results agree to "
                               "round-off)",
                               drumbeat::sim::SimulationOptions{}.sort_every_rebuilds));
    app.add_option("--threads", o.threads,
                   "OpenMP threads of the step (default: OMP_NUM_THREADS, else every core; "
                   "a run is reproducible for a fixed thread count)")
        ->check(CLI::Range(1, 1024));
    app.add_option("--progress-every", o.progress_every,
                   "seconds of wall time between progress lines when stderr is not a terminal "
                   "(a log file, mpirun; default 60; 0 = at every frame); on a terminal the "
                   "line is redrawn four times a second")
        ->check(CLI::Validator(
            [](const std::string& text) {
                // (CLI::Range lets NaN through: no comparison with it is true)
                const double v = std::strtod(text.c_str(), nullptr);
                return std::isfinite(v) ? std::string()
                                        : "value " + text + " is not a finite number";
            },
            "FINITE"))
        ->check(CLI::Range(0.0, 1e9));
    app.add_option("--balance", o.balance,
                   "the threads' shares of the work: fixed (default; a run is reproducible for "
                   "a fixed thread count) or time (follow the threads' measured speeds, "
                   "re-chosen at each neighbour rebuild: faster where the cores run at "
                   "different speeds, reproducible to rounding only)")
        ->check(CLI::IsMember({"fixed", "time"}));
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) {
            return app.exit(e);
        }
        err << "drumbeat-sim: error: " << e.what() << "\n";
        return 2;
    }
    const auto refuse = [&err](const char* why) {
        err << "drumbeat-sim: error: " << why << "\n";
        return 2;
    };
    if (!o.resume.empty()) {
        if (!o.scene.empty() || !o.out.empty() || !o.streams.empty() || !o.overrides.empty() ||
            !o.from.empty() || o.check) {
            return refuse("--resume RUN.h5 takes no scene, --out, --stream, --set, --from or "
                          "--check: the run goes on in its own file with its own scene "
                          "(allowed: --duration, --threads)");
        }
    } else if (o.scene.empty()) {
        return refuse("a scene file is required (or --resume RUN.h5)");
    }
    if (o.at && o.from.empty()) {
        return refuse("--at T needs --from RUN.h5");
    }
    if (!o.from.empty() && !o.out.empty()) {
        std::error_code ec;
        if (o.out == o.from || std::filesystem::equivalent(o.out, o.from, ec)) {
            return refuse("--out names the --from run file: a branch is written to a new file "
                          "(the parent is kept)");
        }
    }
    if (app.count("--out") > 0 && o.out.empty()) {
        err << "drumbeat-sim: error: --out: empty file name; allowed: a path for the HDF5 "
               "run file (or no --out)\n";
        return 2;
    }
    try {
        return run(o, ranks);
    } catch (const drumbeat::ConfigError& e) {
        err << config_line(e, o.resume.empty() ? o.scene : o.resume) << "\n";
        return 2;
    } catch (const drumbeat::IoError& e) {
        // After a failed write, HDF5 1.10.8 keeps the file registered and its exit handler
        // crashes (docs/RECORDER.md): leave without running atexit handlers. Only rank 0
        // writes files; the others' input errors are rank 0's too.
        err << "drumbeat-sim: error: " << e.what() << "\n";
        std::fflush(nullptr);
        std::_Exit(2);
    } catch (const std::exception& e) {
        std::cerr << "drumbeat-sim: error: " << e.what() << "\n";
        std::fflush(nullptr);
        std::_Exit(1);
    }
}
