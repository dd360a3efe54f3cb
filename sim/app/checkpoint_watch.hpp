#pragma once
/// @file checkpoint_watch.hpp
/// When drumbeat-sim writes checkpoints (docs/HDF5_LAYOUT.md "Checkpoints"): at the first frame
/// at or after each multiple of output.checkpoint_interval and at a clean stop (the end, or a
/// signal; none twice for one step). The schedule depends only on the simulated time, so a
/// resumed run takes the checkpoints the run that was never stopped takes. The first checkpoint
/// at or after each multiple of output.checkpoint_keep_interval is also kept for good (copied to
/// /checkpoint/kept). Each checkpoint is in the file when at_frame()/at_stop() returns.
///
/// Test hook: DRUMBEAT_TEST_KILL_AT_TIME=T makes the process SIGKILL itself at the first frame at
/// or after T s (after that frame's checkpoint, if any).
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/sim/simulation.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace drumbeat::sim::app {

class CheckpointWatch {
public:
    /// `file` null or `interval` <= 0: no checkpoints; `keep_interval` <= 0: none kept for good.
    /// `time`: the run's clock now; `last_step`: the step of a checkpoint the state comes from
    /// (a resume), else the current step. `funnel`: under MPI, the rank's sink (MpiFunnelSink);
    /// then every rank takes the checkpoints (capture is collective) and flushes the funnel
    /// before each, and the rank with a `file` (rank 0) writes them.
    CheckpointWatch(recorder::FileSink* file, double interval, double keep_interval, double dt,
                    double time, std::uint64_t last_step, recorder::EventSink* funnel = nullptr);

    /// At a frame (the collector was just flushed).
    void at_frame(Simulation& sim);
    /// At a clean stop.
    void at_stop(Simulation& sim);
    /// "checkpoints …" for the run summary (empty when none was written).
    [[nodiscard]] std::string summary() const;

private:
    /// The next multiple of `interval` after t.
    [[nodiscard]] double next_after(double t, double interval) const;
    void write(Simulation& sim);

    recorder::FileSink* m_file;
    recorder::EventSink* m_funnel;
    bool m_on; ///< checkpoints are taken (on this rank)
    double m_interval;
    double m_dt;
    double m_keep_interval;
    double m_next = 0;
    double m_next_keep = 0;
    std::uint64_t m_kept = 0;
    std::uint64_t m_last_step;
    std::optional<double> m_kill_at;
    std::uint64_t m_written = 0;
    std::size_t m_bytes = 0; ///< of the last checkpoint's arrays
    double m_capture = 0;    ///< s, Σ
    double m_write = 0;      ///< s, Σ (the wait for the writer thread, which flushes first)
    double m_last_time = 0;  ///< s
};

} // namespace drumbeat::sim::app
