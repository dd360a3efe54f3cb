#pragma once
/// @file file_source.hpp
/// File replay: feeds a run file's events and frames to the analyzer's accumulation code
/// (RegionAccumulator, EnergySpectrum, MonteCarloEstimator, AcnnIndex, LaceyIndex) — the same
/// functions the live source calls, so replay and live give identical numbers (docs/DESIGN.md §6).
///
/// Reading is limited to what the analysis needs:
///   * events: only the columns asked for (default time + position + pair + total energy,
///     schema::event_columns::analysis) and only the rows of the windows, found through the
///     file's time index (RunFileReader::for_each_batch). Overlapping or touching windows are
///     merged into disjoint spans [a, b) read once each, in time order;
///   * frames: only the frames whose time lies in one of the windows (t0 <= t_f < t1).
/// The run's span is [start, end): start = the earlier of the first frame time and the first
/// event time (0 for an empty run), end = /meta end_time (at least start).
#include "drumbeat/analyzer/region_accumulator.hpp"
#include "drumbeat/analyzer/time_window.hpp"
#include "drumbeat/schema/run_file_reader.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

namespace drumbeat::analyzer {

/// What one replay read (for tests and benchmarks).
struct ReplayStats {
    std::uint64_t events_read = 0; ///< event rows delivered to the consumers
    std::uint64_t frames_read = 0; ///< frames read and delivered
    std::size_t spans = 0;         ///< disjoint time spans read
};

class FileSource {
public:
    /// Rows per event batch handed to consumers: one chunk of the writer's default, so that a
    /// batch of the analysis columns (1.6 MiB) stays in cache between reading and binning.
    static constexpr std::size_t kDefaultBatchRows = 65'536;

    /// Opens the run read-only (IoError for a missing or non-HDF5 file, SchemaMismatch for
    /// another schema version — both from schema::RunFileReader).
    static FileSource open(const std::filesystem::path& path);

    [[nodiscard]] const schema::RunMeta& meta() const noexcept { return m_reader.meta(); }
    [[nodiscard]] const schema::RunFileReader& reader() const noexcept { return m_reader; }
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return m_reader.path(); }
    [[nodiscard]] const std::vector<double>& frame_times() const noexcept { return m_frame_times; }
    /// [start, end) of the run, see the file comment.
    [[nodiscard]] TimeWindow span() const noexcept { return m_span; }
    /// Disjoint, sorted union of the windows (touching windows merge).
    [[nodiscard]] static std::vector<TimeWindow> merge(std::vector<TimeWindow> windows);
    /// Indices of the frames with a time in one of the windows, ascending.
    [[nodiscard]] std::vector<std::uint64_t>
    frames_in(const std::vector<TimeWindow>& windows) const;

    /// Delivers the events of the union of the windows in batches of at most batch_rows.
    std::uint64_t
    for_each_event_batch(const std::vector<TimeWindow>& windows,
                         const std::function<void(const schema::EventBatch&)>& callback,
                         schema::ColumnSet columns = schema::event_columns::analysis,
                         std::size_t batch_rows = kDefaultBatchRows) const;
    /// Delivers the frames of the windows (frames_in), in time order.
    std::uint64_t for_each_frame(const std::vector<TimeWindow>& windows,
                                 const std::function<void(const schema::Frame&)>& callback) const;

    /// Feeds the accumulator the events and frames of its windows. The events are read in
    /// batches of whole chunks (batch_rows rounded down to a multiple of the chunk rows). With
    /// `threads` >= 2, `threads` reading threads read and decode batches at once (each its own
    /// chunks, outside HDF5's lock: RunFileReader::read_column_rows), up to 2 * threads batches
    /// ahead, while this thread bins them in row order, and the accumulator bins its grids on up
    /// to `threads` threads (RegionAccumulator::set_threads); 0 means every core. The
    /// accumulator sees the same events in the same order whatever `threads` and batch_rows, so
    /// the sums are bit for bit those of the serial replay (threads = 1).
    ReplayStats replay(RegionAccumulator& accumulator, std::size_t batch_rows = kDefaultBatchRows,
                       unsigned threads = 1) const;

private:
    explicit FileSource(schema::RunFileReader reader);

    schema::RunFileReader m_reader;
    std::vector<double> m_frame_times;
    TimeWindow m_span;
};

} // namespace drumbeat::analyzer
