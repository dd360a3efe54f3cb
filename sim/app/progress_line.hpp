#pragma once
/// @file progress_line.hpp
/// drumbeat-sim's progress line on stderr: simulated time, steps/s, particle-steps/s, events/s
/// and the ETA of this process's part of the run. A resumed run counts its time, steps and
/// events from the checkpoint it started at, not from t = 0 (its ETA would otherwise assume the
/// earlier part was simulated in this process's wall time). On a terminal the line is redrawn
/// four times a second; in a log file (batch runs, mpirun) one full line is written every
/// `log_every` s of wall time (drumbeat-sim --progress-every; 0: at every frame).
#include "drumbeat/sim/simulation.hpp"

#include <chrono>
#include <cstddef>
#include <string>

namespace drumbeat::sim::app {

/// "t = … / … s  … steps/s  … M particle-steps/s  … events/s  ETA … s" for the progress `now`
/// of a process that started at `from` `wall` s ago.
[[nodiscard]] std::string progress_text(const RunProgress& from, const RunProgress& now,
                                        double wall, std::size_t particles);

class ProgressLine {
public:
    ProgressLine(bool enabled, double log_every, std::size_t particles, const RunProgress& start);
    void update(const RunProgress& p);
    void finish();

private:
    bool m_enabled;
    bool m_tty;
    std::chrono::duration<double> m_period;
    std::size_t m_particles;
    RunProgress m_from;
    std::chrono::steady_clock::time_point m_start;
    std::chrono::steady_clock::time_point m_last;
};

} // namespace drumbeat::sim::app
