// sim_bench: throughput of the whole DEM step (forces, walls, neighbour rebuilds, energy
// accounting, events) on a scene, by default scenes/paper-F10-n40.json (15,000 particles).
// Not a timed test: it prints figures for docs/PERFORMANCE.md.
//
// Procedure. Load the scene (with --set overrides), fill it exactly as drumbeat-sim does
// (DrumFiller with the scene's seed, insertion order; Morton-sorted once when --sort-every > 0, as
// a run is after its first re-sorts, or before adding with --sort), settle
// with the drum at rest for --settle seconds (default 0.1 s: shorter than the scene's
// time.settle_time so that a benchmark run takes minutes, not a quarter of an hour; the bed has
// landed and is close to rest by then), rotate for --warmup steps, then time --repeats repeats
// of --steps steps for every sink mode in --sink (the modes are interleaved within a repeat so
// that the slowly changing bed affects them alike):
//   none    no sink: events are built and counted but not batched (events off)
//   null    recorder::NullSink: events are built, batched and handed over, then discarded
//   memory  recorder::MemorySink: events are kept in memory (cleared between repeats)
//   file    recorder::FileSink: events go to an HDF5 run file (--file-out) on the writer thread;
//           the figure against `null` is the recording overhead of drumbeat-sim --out
// Each repeat calls Simulation::step() N times and flush_events() once; no frames or ledger rows
// are written (drumbeat-sim writes one every output.frame_interval, ~3,900 steps here).
//
// Figures per mode: median and best particle-steps/s and steps/s; events per simulated second
// and per wall second; bytes per stored event; neighbour rebuilds per step; open contacts per
// particle (the engine's count: pair + wall contacts) and, counted here independently from the
// positions, the pair coordination 2·P/N and wall contacts per particle.
//
// --write-data FILE writes the state after the warm-up as a LAMMPS/LIGGGHTS data file
// (atom_style sphere/granular: id type diameter density x y z, plus velocities), which
// tools/bench/peers/run_peers.sh uses so that the peers start from the same bed.
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/recorder/null_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/sim/drum_filler.hpp"
#include "drumbeat/sim/neighbour_list.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/spatial_order.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <numbers>
#include <omp.h>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#ifndef DRUMBEAT_SOURCE_DIR
#define DRUMBEAT_SOURCE_DIR "."
#endif

namespace {

using drumbeat::sim::Simulation;
using Clock = std::chrono::steady_clock;

struct Options {
    std::string scene = std::string(DRUMBEAT_SOURCE_DIR) + "/scenes/paper-F10-n40.json";
    std::uint64_t steps = 2000;
    int repeats = 3;
    double settle = 0.1;
    std::uint64_t warmup = 500;
    std::string sinks = "none,null,memory";
    std::string file_out = "/tmp/drumbeat-sim-bench.h5";
    int threads = drumbeat::sim::SimulationOptions{}.threads; ///< 0: omp_get_max_threads()
    bool sort = false;
    unsigned sort_every = drumbeat::sim::SimulationOptions{}.sort_every_rebuilds;
    double skin = -1; ///< m; < 0: the engine's default (0.3 × the smallest radius)
    bool one_by_one = false;
    std::string balance = "fixed";
    std::string write_data;
    std::string read_data;
    std::vector<std::string> overrides;
};

struct Sample {
    double wall = 0;          // s
    std::uint64_t events = 0; // events made during the repeat
    std::uint64_t builds = 0; // neighbour rebuilds during the repeat
    double bytes_per_event = 0;
    double open_per_particle = 0;
};

std::string read_first(const char* path, const std::string& key) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind(key, 0) == 0) {
            const auto colon = line.find(':');
            return colon == std::string::npos ? line : line.substr(colon + 2);
        }
    }
    return "?";
}

std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return fmt::format("{} {} {}", a, b, c);
}

void print_machine() {
    fmt::print("machine    nproc {} (hardware_concurrency {}), CPU \"{}\", {} MHz\n",
               ::sysconf(_SC_NPROCESSORS_ONLN), std::thread::hardware_concurrency(),
               read_first("/proc/cpuinfo", "model name"), read_first("/proc/cpuinfo", "cpu MHz"));
    fmt::print("load       {} (1, 5, 15 min) at start\n", load_average());
}

void fill_like_cli(Simulation& sim, const drumbeat::schema::Scene& scene, bool sort) {
    if (!scene.particles.empty()) {
        sim.add_scene_particles();
        return;
    }
    auto placed = drumbeat::sim::DrumFiller().fill(scene);
    if (sort) { // an experiment, not what drumbeat-sim does: Morton order of the fill
        std::vector<Eigen::Vector3d> x;
        for (const auto& p : placed) {
            x.push_back(p.position);
        }
        double d_max = 0;
        for (const auto& species : scene.species) {
            d_max = std::max(d_max, species.diameter);
        }
        placed = drumbeat::sim::gather_in_order(placed, drumbeat::sim::spatial_order(x, d_max));
    }
    for (const auto& p : placed) {
        sim.add_particle(p.species, p.position);
    }
}

/// Adds the particles of a data file written by --write-data (Atoms: id type diameter density x y
/// z; Velocities: id vx vy vz wx wy wz); type t is species t − 1. Contact history is not stored,
/// so the first steps re-grow the tangential springs. Returns the particle count.
std::size_t read_data_file(Simulation& sim, const drumbeat::schema::Scene& scene,
                           const std::string& path, bool sort) {
    std::ifstream in(path);
    if (!in) {
        throw drumbeat::IoError(fmt::format("cannot read {}", path));
    }
    struct Row {
        int species = 0;
        Eigen::Vector3d x, v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
    };
    std::vector<Row> rows;
    std::string line;
    int section = 0; // 1 atoms, 2 velocities
    while (std::getline(in, line)) {
        if (line.rfind("Atoms", 0) == 0) {
            section = 1;
            continue;
        }
        if (line.rfind("Velocities", 0) == 0) {
            section = 2;
            continue;
        }
        std::istringstream ss(line);
        std::size_t id = 0;
        if (section == 0 || !(ss >> id) || id == 0) {
            continue;
        }
        if (rows.size() < id) {
            rows.resize(id);
        }
        Row& r = rows[id - 1];
        if (section == 1) {
            int type = 0;
            double diameter = 0, density = 0;
            ss >> type >> diameter >> density >> r.x.x() >> r.x.y() >> r.x.z();
            r.species = type - 1;
            if (r.species < 0 || r.species >= static_cast<int>(scene.species.size()) ||
                std::abs(diameter - scene.species[static_cast<std::size_t>(r.species)].diameter) >
                    1e-9) {
                throw drumbeat::ConfigError(
                    "", fmt::format("{}: atom {} (type {}, diameter {}) matches no species of the "
                                    "scene",
                                    path, id, type, diameter));
            }
        } else {
            ss >> r.v.x() >> r.v.y() >> r.v.z() >> r.w.x() >> r.w.y() >> r.w.z();
        }
    }
    if (sort) { // an experiment: Morton order by cells of the largest diameter
        std::vector<Eigen::Vector3d> x;
        double d_max = 0;
        for (const auto& r : rows) {
            x.push_back(r.x);
        }
        for (const auto& sp : scene.species) {
            d_max = std::max(d_max, sp.diameter);
        }
        rows = drumbeat::sim::gather_in_order(rows, drumbeat::sim::spatial_order(x, d_max));
    }
    for (const auto& r : rows) {
        sim.add_particle(r.species, r.x, r.v, r.w);
    }
    return rows.size();
}

/// Pair contacts (|x_i − x_j| < r_i + r_j) and wall contacts counted from the positions alone.
std::pair<std::size_t, std::size_t> count_contacts(const Simulation& sim, double D, double L) {
    drumbeat::sim::NeighbourList list(1e-9);
    list.build(sim.positions(), sim.radii());
    const auto x = sim.positions();
    const auto r = sim.radii();
    std::size_t pairs = 0;
    for (const auto& p : list.pairs()) {
        const double s = r[p.i] + r[p.j];
        pairs += (x[p.i] - x[p.j]).squaredNorm() < s * s ? 1 : 0;
    }
    std::size_t walls = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        walls += std::hypot(x[i].x(), x[i].y()) > 0.5 * D - r[i] ? 1 : 0;
        walls += x[i].z() < r[i] ? 1 : 0;
        walls += x[i].z() > L - r[i] ? 1 : 0;
    }
    return {pairs, walls};
}

void write_data(const Simulation& sim, const drumbeat::schema::Scene& scene,
                const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
        throw drumbeat::IoError(fmt::format("cannot write {}", path));
    }
    const double R = 0.5 * scene.drum.diameter;
    const double m = 0.02 * scene.drum.diameter;
    const int types = static_cast<int>(scene.species.size());
    fmt::print(f, "drumbeat sim_bench state at t = {} s (settled, then rotated)\n\n", sim.time());
    fmt::print(f, "{} atoms\n{} atom types\n\n", sim.size(), types);
    fmt::print(f, "{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n\n", -R - m, R + m, -R - m, R + m,
               -m, scene.drum.length + m);
    const auto x = sim.positions();
    const auto v = sim.velocities();
    const auto w = sim.angular_velocities();
    const auto r = sim.radii();
    const auto mass = sim.masses();
    // The arrays are in storage order (re-sorted with --sort-every); the species of the run
    // metadata are by particle id: write each row under its id, with the species of that id.
    const auto ids = sim.ids();
    const auto species_of = sim.run_meta().particles.species;
    fmt::print(f, "Atoms # sphere\n\n");
    for (std::size_t i = 0; i < sim.size(); ++i) {
        const double vol = 4.0 / 3.0 * std::numbers::pi * r[i] * r[i] * r[i];
        fmt::print(f, "{} {} {:.9g} {:.9g} {:.17g} {:.17g} {:.17g}\n", ids[i] + 1,
                   species_of[ids[i]] + 1, 2 * r[i], mass[i] / vol, x[i].x(), x[i].y(), x[i].z());
    }
    fmt::print(f, "\nVelocities\n\n");
    for (std::size_t i = 0; i < sim.size(); ++i) {
        fmt::print(f, "{} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", ids[i] + 1, v[i].x(),
                   v[i].y(), v[i].z(), w[i].x(), w[i].y(), w[i].z());
    }
    std::fclose(f);
}

double median(std::vector<double> a) {
    std::sort(a.begin(), a.end());
    const std::size_t n = a.size();
    return n == 0 ? 0.0 : (n % 2 == 1 ? a[n / 2] : 0.5 * (a[n / 2 - 1] + a[n / 2]));
}

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start <= s.size()) {
        const auto comma = s.find(',', start);
        const auto end = comma == std::string::npos ? s.size() : comma;
        if (end > start) {
            out.push_back(s.substr(start, end - start));
        }
        start = end + 1;
    }
    return out;
}

Sample time_repeat(Simulation& sim, std::uint64_t steps, drumbeat::recorder::EventSink* sink,
                   drumbeat::recorder::MemorySink* memory) {
    sim.set_sink(sink);
    if (memory != nullptr) {
        memory->begin_run(sim.run_meta()); // clears what the previous repeat stored
    }
    const std::uint64_t events0 = sim.event_count();
    const std::uint64_t builds0 = sim.neighbour_builds();
    const auto t0 = Clock::now();
    for (std::uint64_t s = 0; s < steps; ++s) {
        sim.step();
    }
    sim.flush_events();
    const auto t1 = Clock::now();
    Sample out;
    out.wall = std::chrono::duration<double>(t1 - t0).count();
    out.events = sim.event_count() - events0;
    out.builds = sim.neighbour_builds() - builds0;
    out.open_per_particle =
        static_cast<double>(sim.open_contacts()) / static_cast<double>(sim.size());
    if (memory != nullptr && !memory->events().empty()) {
        const auto& b = memory->events();
        const double bytes =
            static_cast<double>(b.events.size() * sizeof(drumbeat::schema::CollisionEvent) +
                                b.ids.size() * sizeof(drumbeat::schema::EventIds));
        out.bytes_per_event = bytes / static_cast<double>(b.size());
    }
    sim.set_sink(nullptr);
    return out;
}

int run(const Options& o) {
    print_machine();
    if (o.threads > 0) {
        omp_set_num_threads(o.threads);
    }
    fmt::print("threads    {} (the force loop splits the pair list and the walls; "
               "force_account.hpp), shares {}\n",
               o.threads > 0 ? o.threads : omp_get_max_threads(),
               o.balance == "time" ? "balanced by time" : "fixed");
    fmt::print("pairs      {}\n", o.one_by_one ? "one by one (contact_model.hpp)"
                                               : "in SIMD batches (contact_batch.hpp)");
    const auto scene = drumbeat::schema::SceneLoader::load_file(o.scene, o.overrides);
    drumbeat::sim::SimulationOptions sim_options;
    sim_options.sort_every_rebuilds = o.sort_every;
    sim_options.skin = o.skin;
    sim_options.threads = o.threads;
    sim_options.pair_batches = !o.one_by_one;
    sim_options.balance_by_time = o.balance == "time";
    Simulation sim(scene, sim_options);
    const auto t_fill = Clock::now();
    if (o.read_data.empty()) {
        fill_like_cli(sim, scene, o.sort);
    } else {
        read_data_file(sim, scene, o.read_data, o.sort);
    }
    // A drumbeat-sim run re-sorts every `--sort-every` rebuilds from its 20th on: any window a
    // user times lies after such a sort. Without this the timed steps began in the file's (or
    // the filler's) order and ran ~1.25x slower on two threads until the first re-sort
    // (docs/PERFORMANCE.md "Sorted at the start").
    const bool sorted_at_start = o.sort_every > 0 && !o.sort;
    if (sorted_at_start) {
        sim.sort_particles();
    }
    const double n = static_cast<double>(sim.size());
    fmt::print("scene      {} ({}): {} particles, dt = {:.4g} us, min steps per contact {:.1f}, "
               "fill {:.2f} s{}\n",
               scene.name, o.scene, sim.size(), sim.time_step() * 1e6, sim.min_steps_per_contact(),
               std::chrono::duration<double>(Clock::now() - t_fill).count(),
               (o.read_data.empty() ? std::string() : " (state read from " + o.read_data + ")") +
                   (o.sort ? std::string(" (Morton-sorted: --sort)") : std::string()) +
                   (sorted_at_start ? std::string(" (sorted once at the start: --sort-every)")
                                    : std::string()));
    for (std::size_t m = 0; m < scene.materials.size(); ++m) {
        const auto& mat = scene.materials[m];
        const double g = scene.used_shear_modulus(static_cast<int>(m));
        fmt::print("material   {}: G used {:.6g} Pa, nu {}, E = 2G(1+nu) = {:.6g} Pa, rho {}\n",
                   mat.name, g, mat.poisson, 2 * g * (1 + mat.poisson), mat.density);
    }
    const auto t_settle = Clock::now();
    const double settled = o.settle > 0 ? sim.settle(o.settle) : 0.0;
    const double settle_wall = std::chrono::duration<double>(Clock::now() - t_settle).count();
    fmt::print("settle     {:.3f} s simulated with the drum at rest (scene asks up to {} s; "
               "--settle {}) in {:.1f} s wall\n",
               settled, scene.time.settle_time, o.settle, settle_wall);
    const auto t_warm = Clock::now();
    for (std::uint64_t s = 0; s < o.warmup; ++s) {
        sim.step();
    }
    fmt::print("warm-up    {} steps of rotation at {:.4g} rad/s in {:.1f} s wall\n", o.warmup,
               scene.drum_omega(), std::chrono::duration<double>(Clock::now() - t_warm).count());
    if (!o.write_data.empty()) {
        write_data(sim, scene, o.write_data);
        fmt::print("data       {} written (LAMMPS/LIGGGHTS atom_style sphere/granular)\n",
                   o.write_data);
    }

    const auto modes = split(o.sinks);
    drumbeat::recorder::NullSink null_sink;
    drumbeat::recorder::MemorySink memory_sink;
    std::unique_ptr<drumbeat::recorder::FileSink> file_sink;
    if (std::find(modes.begin(), modes.end(), "file") != modes.end()) {
        file_sink = std::make_unique<drumbeat::recorder::FileSink>(o.file_out);
        auto meta = sim.run_meta();
        meta.run_id = "00000000000000000000000000000001";
        file_sink->begin_run(meta);
    }
    std::vector<std::vector<Sample>> samples(modes.size());
    for (int r = 0; r < o.repeats; ++r) {
        for (std::size_t k = 0; k < modes.size(); ++k) {
            drumbeat::recorder::EventSink* sink = nullptr;
            drumbeat::recorder::MemorySink* memory = nullptr;
            if (modes[k] == "null") {
                sink = &null_sink;
            } else if (modes[k] == "memory") {
                sink = memory = &memory_sink;
            } else if (modes[k] == "file") {
                sink = file_sink.get();
            } else if (modes[k] != "none") {
                throw drumbeat::ConfigError(
                    "", fmt::format("--sink: unknown mode '{}'; allowed: none, null, memory, file",
                                    modes[k]));
            }
            const Sample s = time_repeat(sim, o.steps, sink, memory);
            samples[k].push_back(s);
            fmt::print("  repeat {} {:<6} {:7.3f} s  {:6.3f} M particle-steps/s  {:7.1f} "
                       "steps/s  {} events  {} rebuilds\n",
                       r + 1, modes[k], s.wall, n * static_cast<double>(o.steps) / s.wall * 1e-6,
                       static_cast<double>(o.steps) / s.wall, s.events, s.builds);
            std::fflush(stdout);
        }
    }
    if (file_sink) {
        drumbeat::recorder::RunStatus status;
        status.events = file_sink->events_accepted();
        file_sink->end_run(status);
        const auto bytes = std::filesystem::file_size(o.file_out);
        fmt::print("file       {}: {} events, {:.2f} B/event on disk (events, index, meta)\n",
                   o.file_out, status.events,
                   static_cast<double>(bytes) /
                       static_cast<double>(std::max<std::uint64_t>(status.events, 1)));
    }
    const auto [pair_contacts, wall_contacts] =
        count_contacts(sim, scene.drum.diameter, scene.drum.length);

    const double steps = static_cast<double>(o.steps);
    const double sim_time = steps * sim.time_step();
    fmt::print("\nresults    {} particles, {} steps x {} repeats per mode, dt = {:.4g} us\n",
               sim.size(), o.steps, o.repeats, sim.time_step() * 1e6);
    fmt::print("{:<7} {:>9} {:>9} {:>9} {:>9} {:>11} {:>11} {:>7} {:>9} {:>8}\n", "sink",
               "MPS/s med", "MPS/s best", "steps/s", "best", "ev/sim s", "ev/wall s", "B/ev",
               "rebuild/st", "open/N");
    for (std::size_t k = 0; k < modes.size(); ++k) {
        std::vector<double> ps, events, builds, open, walls;
        double bytes = 0;
        for (const auto& s : samples[k]) {
            ps.push_back(steps / s.wall);
            events.push_back(static_cast<double>(s.events));
            builds.push_back(static_cast<double>(s.builds));
            open.push_back(s.open_per_particle);
            walls.push_back(s.wall);
            bytes = std::max(bytes, s.bytes_per_event);
        }
        const double med = median(ps);
        const double best = *std::max_element(ps.begin(), ps.end());
        fmt::print("{:<7} {:>9.3f} {:>10.3f} {:>9.1f} {:>9.1f} {:>11.4g} {:>11.4g} {:>7} "
                   "{:>10.4f} {:>8.3f}\n",
                   modes[k], med * n * 1e-6, best * n * 1e-6, med, best, median(events) / sim_time,
                   median(events) / median(walls),
                   bytes > 0 ? fmt::format("{:.0f}", bytes) : std::string("-"),
                   median(builds) / steps, median(open));
    }
    fmt::print("contacts   at the end: pair coordination 2P/N = {:.3f} (P = {} pair contacts), "
               "wall contacts per particle {:.4f}; the engine's open contacts per particle "
               "(pairs + walls, each once) is the open/N column\n",
               2.0 * static_cast<double>(pair_contacts) / n, pair_contacts,
               static_cast<double>(wall_contacts) / n);
    fmt::print("pairs      {} candidate pairs in the neighbour list ({:.2f} per particle), "
               "{:.0f} % of them touching\n",
               sim.candidate_pairs(), static_cast<double>(sim.candidate_pairs()) / n,
               100.0 * static_cast<double>(pair_contacts) /
                   static_cast<double>(std::max<std::size_t>(sim.candidate_pairs(), 1)));
    fmt::print("sizes      CollisionEvent {} B, EventIds {} B (scene output.event_ids = {})\n",
               sizeof(drumbeat::schema::CollisionEvent), sizeof(drumbeat::schema::EventIds),
               scene.output.event_ids);
    fmt::print("shares     of the threads' work at the end: {:.3f}\n",
               fmt::join(sim.thread_shares(), " "));
    fmt::print("load       {} (1, 5, 15 min) at the end\n", load_average());
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"sim_bench: DEM step throughput on a scene (see docs/PERFORMANCE.md)"};
    app.add_option("scene", o.scene, "scene file (default scenes/paper-F10-n40.json)");
    app.add_option("--steps", o.steps, "timed steps per repeat")->check(CLI::PositiveNumber);
    app.add_option("--repeats", o.repeats, "repeats per sink mode")->check(CLI::PositiveNumber);
    app.add_option("--settle", o.settle,
                   "settling time (s) with the drum at rest; shorter than the scene's "
                   "time.settle_time by default (0 = none)");
    app.add_option("--warmup", o.warmup, "untimed steps of rotation before timing");
    app.add_option("--sink", o.sinks, "comma list of none|null|memory|file (none = events off)");
    app.add_option("--file-out", o.file_out, "run file of the `file` sink mode");
    app.add_option("--threads", o.threads,
                   "OpenMP threads (default: the library's, 0 = OMP_NUM_THREADS, else every "
                   "core, as drumbeat-sim)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--balance", o.balance, "threads' shares: fixed (default) or time")
        ->check(CLI::IsMember({"fixed", "time"}));
    app.add_flag(
        "--sort", o.sort,
        "Morton-sort the particles before adding them (with --sort-every 0: a sorted start "
        "that is never re-sorted)");
    app.add_option("--sort-every", o.sort_every,
                   fmt::format("re-sort spatially every N neighbour rebuilds, and once before "
                               "the warm-up (default: the library's, {}, as drumbeat-sim)",
                               drumbeat::sim::SimulationOptions{}.sort_every_rebuilds));
    app.add_option("--skin", o.skin,
                   "Verlet skin (m; default: 0.3 x the smallest radius, as drumbeat-sim)")
        ->check(CLI::PositiveNumber);
    app.add_flag("--one-by-one", o.one_by_one,
                 "evaluate the touching pairs one by one, not in SIMD batches (contact_batch.hpp)");
    app.add_option("--write-data", o.write_data,
                   "write the warmed-up state as a LAMMPS/LIGGGHTS data file");
    app.add_option("--read-data", o.read_data,
                   "start from a data file written by --write-data instead of filling");
    app.add_option("--set", o.overrides, "scene override KEY=VALUE (repeatable)");
    CLI11_PARSE(app, argc, argv);
    try {
        return run(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sim_bench: error: %s\n", e.what());
        return 2;
    }
}
