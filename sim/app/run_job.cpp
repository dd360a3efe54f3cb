#include "run_job.hpp"

#include "busy_machine.hpp"
#include "check_report.hpp"
#include "checkpoint_watch.hpp"
#include "drumbeat/recorder/fan_out_sink.hpp"
#include "drumbeat/recorder/null_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/drum_filler.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/simulation_checkpoint.hpp"
#include "drumbeat/sim/stability_error.hpp"
#include "phase_rates.hpp"
#include "progress_line.hpp"
#include "rank_group.hpp"
#include "run_sinks.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <optional>
#include <random>
#include <unistd.h>

namespace drumbeat::sim::app {

namespace {

std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
    g_signal = sig;
    g_stop.store(true);
}

/// Keeps the first and last ledger rows and counts what went to the sinks.
class RunWatch final : public recorder::EventSink {
public:
    void begin_run(const schema::RunMeta&) override {}
    void write_events(const schema::EventBatch& batch) override { events += batch.size(); }
    void write_frame(const schema::Frame&) override { ++frames; }
    void write_ledger(const schema::LedgerRecord& row) override {
        if (!first) {
            first = row;
        }
        last = row;
        ++ledger_rows;
    }
    void flush() override {}
    void end_run(const recorder::RunStatus&) override {}

    std::uint64_t events = 0;
    std::uint64_t frames = 0;
    std::uint64_t ledger_rows = 0;
    std::optional<schema::LedgerRecord> first;
    schema::LedgerRecord last{};
};

std::string new_run_id() {
    std::random_device rd;
    const auto now =
        static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
    std::mt19937_64 g((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ now);
    return fmt::format("{:016x}{:016x}", g(), g());
}

void place_particles(Simulation& sim, const schema::Scene& scene) {
    if (!scene.particles.empty()) {
        sim.add_scene_particles();
        return;
    }
    for (const auto& p : DrumFiller().fill(scene)) {
        sim.add_particle(p.species, p.position);
    }
}

/// `open`: the run's open contacts (on ranks the sum of each rank's: it holds the records of
/// the contacts it evaluates).
double contacts_per_particle(const Simulation& sim, std::uint64_t open) {
    return sim.size() > 0 ? static_cast<double>(open) / static_cast<double>(sim.size()) : 0.0;
}

/// Feeds PhaseRates from the run loop's progress reports (one per frame interval).
class PhaseWatch {
public:
    PhaseWatch(PhaseRates& rates, const Simulation& sim, double spin_up)
        : m_rates(rates), m_sim(sim), m_spin_up(spin_up), m_steps(sim.steps()), m_time(sim.time()),
          m_last(std::chrono::steady_clock::now()) {}

    /// `open`: the run's open contacts now.
    void update(const RunProgress& p, std::uint64_t open) {
        const auto now = std::chrono::steady_clock::now();
        if (p.steps == m_steps) {
            return;
        }
        m_rates.add(PhaseRates::rotation_phase(p.time, m_spin_up), p.steps - m_steps,
                    p.time - m_time, std::chrono::duration<double>(now - m_last).count(),
                    contacts_per_particle(m_sim, open));
        m_steps = p.steps;
        m_time = p.time;
        m_last = now;
    }

private:
    PhaseRates& m_rates;
    const Simulation& m_sim;
    double m_spin_up;
    std::uint64_t m_steps;
    double m_time;
    std::chrono::steady_clock::time_point m_last;
};

void print_summary(const Simulation& sim, const RunWatch& watch, double wall, double settled,
                   std::uint64_t run_steps, const PhaseRates& phases) {
    const auto& a = *watch.first;
    const auto& b = watch.last;
    const double mech_a = a.kinetic + a.rotational + a.gravitational + a.elastic;
    const double mech_b = b.kinetic + b.rotational + b.gravitational + b.elastic;
    const double dissipated = (b.dissipated_normal - a.dissipated_normal) +
                              (b.dissipated_tangential - a.dissipated_tangential) +
                              (b.dissipated_rolling - a.dissipated_rolling);
    const double work = b.drive_work - a.drive_work;
    const double defect = work - (mech_b - mech_a) - dissipated;
    const double scale = std::max({std::abs(work), dissipated, 1e-300});
    const double steps = static_cast<double>(run_steps);
    fmt::print("particles  {} ({} thread{}{})\n", sim.size(), sim.threads(),
               sim.threads() == 1 ? "" : "s",
               sim.balance_by_time() && sim.threads() > 1
                   ? ", shares balanced by time: not bit-for-bit reproducible"
                   : "");
    if (settled > 0) {
        fmt::print("settling   {:.3f} s (drum at rest)\n", settled);
    }
    fmt::print("simulated  {:.4f} s in {} steps of {}\n", sim.time(), run_steps,
               si(sim.time_step(), "s"));
    fmt::print("wall time  {:.2f} s of rotation: {:.0f} steps/s, {:.3g} particle-steps/s\n", wall,
               steps / wall, steps * static_cast<double>(sim.size()) / wall);
    fmt::print("{}", phases.report(sim.size(), "phases     ", "           "));
    fmt::print("events     {} ({} frames, {} ledger rows)\n", watch.events, watch.frames,
               watch.ledger_rows);
    fmt::print("energy     drive work {:.6g} J, dissipated {:.6g} J (normal {:.4g}, tangential "
               "{:.4g}, rolling {:.4g}), change of mechanical + elastic {:.6g} J\n",
               work, dissipated, b.dissipated_normal - a.dissipated_normal,
               b.dissipated_tangential - a.dissipated_tangential,
               b.dissipated_rolling - a.dissipated_rolling, mech_b - mech_a);
    if (scale < 1e-12) { // nothing driven or dissipated yet (a charge still falling): no ratio
        fmt::print("closure    {:.3g} J (no drive work or dissipation yet to compare with)\n",
                   defect);
        return;
    }
    fmt::print("closure    {:.3g} J = {:.3g} % of {}\n", defect, 100.0 * std::abs(defect) / scale,
               std::abs(work) >= dissipated ? "the drive work" : "the dissipated energy");
}

recorder::FileSinkOptions file_options(const RunOptions& options) {
    recorder::FileSinkOptions f;
    if (options.start == RunOptions::Start::branch) {
        f.meta_strings = {
            {"parent_run_id", options.source->meta.run_id},
            {"parent_path", std::filesystem::absolute(options.source->path).string()}};
        f.meta_numbers = {{"branch_time", options.source->checkpoint.time}};
    }
    return f;
}

} // namespace

int run_job(const RunOptions& options, const schema::Scene& scene) {
    RankGroup single;
    RankGroup& ranks = options.ranks != nullptr ? *options.ranks : single;
    const bool root = ranks.root();
    using Start = RunOptions::Start;
    const schema::Checkpoint* saved =
        options.start == Start::fill ? nullptr : &options.source->checkpoint;
    recorder::FanOutSink sinks;
    auto watch_owner = std::make_unique<RunWatch>();
    RunWatch& watch = *watch_owner;
    sinks.add(std::move(watch_owner));
    recorder::FileSink* file = nullptr;
    // The run file and streams are rank 0's (the others' output is funnelled to it). A resume
    // writes the file it restores from: rank 0 opens it once every rank has restored (a rank
    // on ranks reads its rows of the checkpoint from the file then).
    const auto open_output = [&] {
        if (root) {
            file = add_output_sinks(sinks, options.out, options.streams, options.allow_remote,
                                    &g_stop, file_options(options));
        }
    };
    if (options.start != Start::resume) {
        open_output();
    }

    SimulationOptions sim_options;
    sim_options.sort_every_rebuilds = options.sort_every;
    sim_options.threads = options.threads;
    if (ranks.size() > 1 && sim_options.threads == 0) {
        sim_options.threads = 1; // one thread per rank unless --threads says otherwise
    }
    sim_options.balance_by_time = options.balance_by_time;
    if (options.start == Start::resume) { // the same run: its own settings
        sim_options.sort_every_rebuilds = SimulationCheckpoint::saved_sort_every(*saved);
        sim_options.balance_by_time = saved->get_value<std::uint8_t>("balance_by_time") != 0;
        if (!options.threads_given) {
            sim_options.threads = SimulationCheckpoint::saved_threads(*saved);
        }
    }
    Simulation sim(scene, sim_options);
    if (saved == nullptr) {
        place_particles(sim, scene);
    } else {
        SimulationCheckpoint::add_particles(sim, *saved);
    }
    for (const auto& w : sim.warnings()) {
        if (root) {
            fmt::print(stderr, "drumbeat-sim: warning: {}\n", w);
        }
    }
    if (const auto busy = busy_machine_warning(sim.threads()); busy && root) {
        fmt::print(stderr, "drumbeat-sim: warning: {}\n", *busy);
    }

    g_stop.store(false);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    sim.set_stop_flag(&g_stop);
    recorder::EventSink& out = ranks.attach(sim, sinks, g_stop, scene.decomposition);
    const std::atomic<bool>& stop = ranks.stop_flag(g_stop);

    double settled = 0;
    PhaseRates phases;
    if (saved != nullptr) {
        const int threads = sim.threads();
        try {
            if (options.start == Start::resume) {
                SimulationCheckpoint::restore(sim, *saved, threads);
            } else {
                SimulationCheckpoint::restore_as_start(sim, *saved, threads);
            }
        } catch (const SchemaMismatch& e) {
            throw ConfigError("", fmt::format("{}: its checkpoint does not fit this build or "
                                              "scene: {}",
                                              options.source->path, e.what()));
        }
        // The state is the simulation's now: the checkpoint keeps its clock and counts alone
        // (its arrays held about 1 kB a particle for the whole run).
        options.source->checkpoint.arrays = {};
        options.source->checkpoint.deferred = {};
        options.source->checkpoint.read_rows = nullptr;
        if (options.start == Start::resume) {
            ranks.barrier(); // every rank has read the checkpoint before rank 0 opens the file
            open_output();
        }
        if (root) {
            fmt::print(stderr, "drumbeat-sim: {} {} at t = {:.6g} s (checkpoint {}, step {})\n",
                       options.start == Start::resume ? "resuming" : "branching from",
                       options.source->path, saved->time, saved->sequence, saved->step);
        }
    } else if (scene.particles.empty() && scene.time.settle_time > 0) {
        if (root) {
            fmt::print(stderr, "drumbeat-sim: settling {} particles (at most {} s)\n", sim.size(),
                       scene.time.settle_time);
        }
        try {
            const std::uint64_t steps = sim.steps();
            const auto start = std::chrono::steady_clock::now();
            settled = sim.settle(scene.time.settle_time);
            phases.add(
                PhaseRates::Phase::settling, sim.steps() - steps, settled,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                contacts_per_particle(sim, ranks.sum(sim.open_contacts())));
        } catch (const StabilityError& e) {
            // Nothing was recorded yet (the run starts after settling): no run file is begun.
            if (!root) {
                return 3;
            }
            fmt::print(stderr,
                       "drumbeat-sim: error: stopped by the stability guard while "
                       "settling: {}\n",
                       e.what());
            return 3;
        }
    }
    // The run starts after settling: a receiver's silence timeout then only covers the run.
    // (An unwritable --out was already refused by add_output_sinks.)
    if (options.start == Start::resume) {
        // Drops what was written after the checkpoint; /meta/scene names the duration now run.
        const std::string scene_json = sim.run_meta().scene_json;
        if (file != nullptr) { // rank 0's
            file->resume_run(*saved, sim.size(),
                             scene_json != options.source->meta.scene_json ? scene_json : "");
        }
    } else {
        schema::RunMeta meta = sim.run_meta();
        meta.run_id = new_run_id();
        out.begin_run(meta);
    }
    sim.set_sink(&out);
    // Under MPI every rank takes each checkpoint (its records collected onto rank 0, which
    // writes it: docs/HDF5_LAYOUT.md "With MPI").
    CheckpointWatch checkpoints(file, scene.output.checkpoint_interval,
                                scene.output.checkpoint_keep_interval, sim.time_step(), sim.time(),
                                options.start == Start::resume ? saved->step : sim.steps(),
                                ranks.size() > 1 ? &out : nullptr);

    recorder::RunStatus status;
    const std::uint64_t first_step = sim.steps();
    ProgressLine progress(options.progress && root, options.progress_every, sim.size(),
                          {sim.time(), sim.time(), first_step, ranks.sum(sim.event_count())});
    const auto run_start = std::chrono::steady_clock::now();
    // (a branch that goes on at its saved speed has no spin-up)
    PhaseWatch phase_watch(
        phases, sim, sim.drum_omega_start() == sim.drum_omega_target() ? 0.0 : scene.drum.spin_up);
    int code = 0;
    try {
        if (!stop.load()) {
            // A resumed run goes on to the scene's duration from the start of rotation.
            const auto total =
                static_cast<std::int64_t>(std::llround(scene.time.duration / sim.time_step()));
            const auto done = static_cast<std::int64_t>(
                std::llround(sim.time() / sim.time_step())); // steps since t = 0
            const double duration =
                options.start != Start::resume
                    ? scene.time.duration
                    : static_cast<double>(std::max<std::int64_t>(total - done, 0)) *
                          sim.time_step();
            sim.run(duration, [&](const RunProgress& local) {
                // The run's events and open contacts: one collective (every rank calls).
                std::array<std::uint64_t, 2> totals{local.events, sim.open_contacts()};
                ranks.sum(totals);
                RunProgress p = local;
                p.events = totals[0];
                progress.update(p);
                phase_watch.update(p, totals[1]);
                checkpoints.at_frame(sim);
            });
        }
        progress.finish();
        checkpoints.at_stop(sim); // the end, or a stop by signal
        // After the checkpoint, so that a resume drops it (docs/HDF5_LAYOUT.md "Frames").
        sim.write_final_output();
    } catch (const StabilityError& e) {
        progress.finish();
        sim.flush_events();
        status.complete = false;
        status.reason = fmt::format("stopped by the stability guard: {}", e.what());
        if (root) {
            fmt::print(stderr, "drumbeat-sim: error: {}\n", status.reason);
        }
        code = 3;
    }
    // Collective: a signal sent to one rank alone stops every rank; rank 0 names that signal.
    const int signal = ranks.max(static_cast<int>(g_signal));
    if (code == 0 && stop.load()) {
        status.complete = false;
        status.reason = fmt::format("stopped by signal {} at t = {:.6g} s (step {})", signal,
                                    sim.time(), sim.steps());
        if (root) {
            fmt::print(stderr, "drumbeat-sim: {}; everything up to there is written\n",
                       status.reason);
        }
        code = 1;
    }
    status.end_time = sim.time();
    status.events = watch.events;
    status.frames = watch.frames;
    status.ledger_rows = watch.ledger_rows;
    out.end_run(status);
    const std::string rank_report = ranks.report(); // collective
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);

    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
    if (watch.first) {
        print_summary(sim, watch, wall, settled, sim.steps() - first_step, phases);
    }
    if (!rank_report.empty() && root) {
        fmt::print("{}\n", rank_report);
    }
    if (const std::string line = checkpoints.summary(); !line.empty()) {
        fmt::print("{}", line);
    }
    if (!options.out.empty() && root) {
        fmt::print("run file   {}\n", options.out);
    }
    return code;
}

} // namespace drumbeat::sim::app
