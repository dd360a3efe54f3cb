#include "checkpoint_watch.hpp"

#include "drumbeat/sim/simulation_checkpoint.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fmt/format.h>

namespace drumbeat::sim::app {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace

CheckpointWatch::CheckpointWatch(recorder::FileSink* file, double interval, double keep_interval,
                                 double dt, double time, std::uint64_t last_step,
                                 recorder::EventSink* funnel)
    : m_file(interval > 0.0 ? file : nullptr), m_funnel(funnel),
      m_on(interval > 0.0 && (file != nullptr || funnel != nullptr)), m_interval(interval),
      m_dt(dt), m_keep_interval(keep_interval), m_last_step(last_step) {
    if (m_on) {
        m_next = next_after(time, m_interval);
        // A resumed run's checkpoint at `time` was kept already if it was due.
        m_next_keep = m_keep_interval > 0.0 ? next_after(time, m_keep_interval) : 0.0;
    }
    if (const char* t = std::getenv("DRUMBEAT_TEST_KILL_AT_TIME"); t != nullptr && *t != '\0') {
        m_kill_at = std::strtod(t, nullptr);
    }
}

void CheckpointWatch::at_frame(Simulation& sim) {
    if (m_on && sim.time() >= m_next - 0.5 * m_dt) {
        write(sim);
        m_next = next_after(sim.time(), m_interval);
    }
    if (m_kill_at && sim.time() >= *m_kill_at - 0.5 * m_dt) {
        std::raise(SIGKILL);
    }
}

void CheckpointWatch::at_stop(Simulation& sim) {
    if (m_on && sim.steps() != m_last_step) {
        write(sim);
    }
}

// Half a step of slack: t is a sum of steps.
double CheckpointWatch::next_after(double t, double interval) const {
    return (std::floor((t + 0.5 * m_dt) / interval) + 1) * interval;
}

void CheckpointWatch::write(Simulation& sim) {
    auto start = std::chrono::steady_clock::now();
    // With the file (rank 0, or one process) the arrays go into it as capture() makes them.
    schema::Checkpoint cp;
    if (m_file != nullptr) {
        m_file->begin_checkpoint(cp);
    }
    SimulationCheckpoint::capture(sim, cp);
    if (m_funnel != nullptr) {
        m_funnel->flush(); // every rank's events up to here into the file first
    }
    m_capture += seconds_since(start);
    m_last_step = sim.steps();
    if (m_file == nullptr) {
        return; // another rank writes it
    }
    cp.keep = m_keep_interval > 0.0 && sim.time() >= m_next_keep - 0.5 * m_dt;
    if (cp.keep) {
        m_next_keep = next_after(sim.time(), m_keep_interval);
        ++m_kept;
    }
    m_bytes = cp.drained_bytes;
    for (const auto& a : cp.arrays) {
        m_bytes += a.rows() * a.row_bytes(); // as in the file (a sparse array's zeros too)
    }
    start = std::chrono::steady_clock::now();
    m_file->write_checkpoint(std::move(cp)); // returns once it is in the file
    m_write += seconds_since(start);
    m_last_time = sim.time();
    ++m_written;
}

std::string CheckpointWatch::summary() const {
    if (m_written == 0) {
        return {};
    }
    const double n = static_cast<double>(m_written);
    return fmt::format(
        "checkpoints {} written, the last at t = {:.6g} s, {} kept for good "
        "({:.3g} MiB of state; each {:.3g} ms to capture, {:.3g} ms more until it is "
        "in the file)\n",
        m_written, m_last_time, m_kept, static_cast<double>(m_bytes) / (1 << 20),
        1e3 * m_capture / n, 1e3 * m_write / n);
}

} // namespace drumbeat::sim::app
