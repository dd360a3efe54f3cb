#include "progress_line.hpp"

#include <algorithm>
#include <cstdio>
#include <fmt/format.h>
#include <unistd.h>

namespace drumbeat::sim::app {

std::string progress_text(const RunProgress& from, const RunProgress& now, double wall,
                          std::size_t particles) {
    const double steps = static_cast<double>(now.steps - from.steps);
    const double rate = wall > 0 ? steps / wall : 0.0;
    const double sim_rate = wall > 0 ? (now.time - from.time) / wall : 0.0;
    const double eta = sim_rate > 0 ? (now.end_time - now.time) / sim_rate : 0.0;
    const double events = wall > 0 ? static_cast<double>(now.events - from.events) / wall : 0.0;
    return fmt::format("t = {:.3f} / {:.3f} s  {:.0f} steps/s  {:.2f} M particle-steps/s  {:.3g} "
                       "events/s  ETA {:.0f} s",
                       now.time, now.end_time, rate, rate * static_cast<double>(particles) * 1e-6,
                       events, eta);
}

ProgressLine::ProgressLine(bool enabled, double log_every, std::size_t particles,
                           const RunProgress& start)
    : m_enabled(enabled), m_tty(::isatty(STDERR_FILENO) != 0),
      m_period(m_tty ? 0.25 : std::max(log_every, 0.0)), m_particles(particles), m_from(start),
      m_start(std::chrono::steady_clock::now()),
      m_last(m_tty ? std::chrono::steady_clock::time_point{} : m_start) {}

void ProgressLine::update(const RunProgress& p) {
    if (!m_enabled) {
        return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - m_last < m_period && (p.time < p.end_time || !m_tty)) {
        return;
    }
    m_last = now;
    const double wall = std::chrono::duration<double>(now - m_start).count();
    std::fprintf(stderr, "%s%s   %s",
                 m_tty ? "\r  " : "progress: ", progress_text(m_from, p, wall, m_particles).c_str(),
                 m_tty ? "" : "\n");
    std::fflush(stderr);
}

void ProgressLine::finish() {
    if (m_enabled && m_tty) {
        std::fprintf(stderr, "\n");
    }
}

} // namespace drumbeat::sim::app
