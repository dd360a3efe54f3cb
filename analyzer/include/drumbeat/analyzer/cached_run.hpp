#pragma once
/// @file cached_run.hpp
/// A run file held in memory for the query service: the event columns the RRTE needs (time f8,
/// position f4×3, pair u1, total energy f4: 25 bytes per event), each position's per-axis
/// buckets (PositionBuckets, 6 bytes per event) and the frames, so a repeated query on another
/// grid or window costs one pass over memory instead of a file read: 31 bytes per event.
///
/// replay(), when every grid is Cartesian, bins each grid and window with a CachedBinner over
/// the window's rows (found by binary search on the time column): one fused pass per event on
/// up to `threads` threads, the sums added in fixed blocks of block_rows rows (CachedBinner:
/// the same result for any thread count; for a window of at most block_rows events bit for bit
/// the file replay's, beyond it the same to round-off). Otherwise (a cylindrical grid) it feeds
/// the RegionAccumulator exactly what FileSource::replay would: the events of the disjoint union
/// of its windows in file order, in batches, bit for bit the file replay. Frames whose time lies
/// in a window go to the accumulator either way.
#include "drumbeat/analyzer/cached_binner.hpp"
#include "drumbeat/analyzer/position_buckets.hpp"
#include "drumbeat/analyzer/region_accumulator.hpp"
#include "drumbeat/analyzer/time_window.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/run_meta.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace drumbeat::analyzer {

class CachedRun {
public:
    /// Reads `path` whole (IoError / SchemaMismatch from the schema reader).
    static CachedRun load(const std::filesystem::path& path);

    [[nodiscard]] const std::filesystem::path& path() const noexcept { return m_path; }
    [[nodiscard]] const schema::RunMeta& meta() const noexcept { return m_meta; }
    [[nodiscard]] bool complete() const noexcept { return m_complete; }
    [[nodiscard]] double end_time() const noexcept { return m_end_time; }
    /// [start, end) exactly as FileSource::span().
    [[nodiscard]] TimeWindow span() const noexcept { return m_span; }
    [[nodiscard]] std::size_t event_count() const noexcept { return m_time.size(); }
    [[nodiscard]] const std::vector<schema::Frame>& frames() const noexcept { return m_frames; }
    /// Bytes that load(path) will hold, from the file's counts (IoError / SchemaMismatch as
    /// load): what the cache checks against its budget before loading.
    [[nodiscard]] static std::size_t bytes_needed(const std::filesystem::path& path);
    /// Bytes held (columns + frames + particle table).
    [[nodiscard]] std::size_t bytes() const noexcept;

    /// Indices of the frames with t0 <= t < t1 for some window, ascending.
    [[nodiscard]] std::vector<std::size_t> frames_in(const std::vector<TimeWindow>& windows) const;
    /// Feeds the accumulator its windows' events and frames; returns the events delivered.
    /// The columns are handed over in place (RegionAccumulator::add(EventColumnView)), the grids
    /// binned on up to `threads` threads (0: every core); the sums are the same for any.
    /// `block_rows`: see above (CachedBinner::kBlockRows by default).
    std::uint64_t replay(RegionAccumulator& accumulator, std::size_t batch_rows = 65536,
                         unsigned threads = 1,
                         std::size_t block_rows = CachedBinner::kBlockRows) const;

private:
    /// The Cartesian path of replay() (see above); returns the events of the merged windows.
    std::uint64_t replay_cartesian(RegionAccumulator& accumulator, unsigned threads,
                                   std::size_t block_rows) const;

    std::filesystem::path m_path;
    schema::RunMeta m_meta;
    bool m_complete = false;
    double m_end_time = 0.0;
    TimeWindow m_span;
    std::vector<double> m_time;       ///< s
    std::vector<float> m_position;    ///< m, x y z per event
    std::vector<std::uint8_t> m_pair; ///< pair index
    std::vector<float> m_energy;      ///< J, the stored total
    PositionBuckets m_buckets;
    std::vector<schema::Frame> m_frames;
};

} // namespace drumbeat::analyzer
