#pragma once
/// @file run_file_reader.hpp
/// Reads a run file (HDF5, schema v1; docs/HDF5_LAYOUT.md): meta, events by time window through
/// the time index, frames and ledger.
///
///   auto reader = RunFileReader::open("run.h5");
///   reader.for_each_batch(2.0, 4.0, 65536, [&](const EventBatch& b) { ... },
///                         event_columns::analysis);
///
/// A window [t0, t1) starts from the last index entry before t0 (at most K rows early) and stops
/// at the first row with time >= t1: it never scans the whole file. Not thread-safe: one reader
/// per thread (it reuses its read buffers), except read_column_rows.
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/event_column_batch.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/ledger_record.hpp"
#include "drumbeat/schema/run_meta.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

namespace drumbeat::schema {

/// Reusable buffers of RunFileReader::read_column_rows (one set per reading thread).
struct ColumnReadBuffers {
    std::vector<unsigned char> stored;  ///< one chunk as stored in the file
    std::vector<unsigned char> decoded; ///< one decoded chunk (rows of part of a chunk)
};

/// Which event columns to read (a bitmask); columns not read are zero in the records.
using ColumnSet = std::uint32_t;

namespace event_columns {
inline constexpr ColumnSet time = 1u << 0; ///< always read
inline constexpr ColumnSet position = 1u << 1;
inline constexpr ColumnSet pair = 1u << 2;
/// The stored total /events/energy. Without `energy_parts` it is delivered in energy_normal,
/// with energy_tangential = energy_rolling = 0, so CollisionEvent::energy() returns it exactly.
inline constexpr ColumnSet energy = 1u << 3;
/// energy_normal, energy_tangential and energy_rolling (energy() then recomputes the total,
/// equal to the stored one: the writer computed it the same way).
inline constexpr ColumnSet energy_parts = 1u << 4;
inline constexpr ColumnSet impact_speed = 1u << 5;
inline constexpr ColumnSet kind = 1u << 6;
inline constexpr ColumnSet ids = 1u << 7; ///< ignored when the file has no /events/ids
inline constexpr ColumnSet all = time | position | pair | energy_parts | impact_speed | kind | ids;
/// What the analyzer bins: time, position, pair, total energy.
inline constexpr ColumnSet analysis = time | position | pair | energy;
} // namespace event_columns

class RunFileReader {
public:
    /// Opens `path` read-only. IoError if it is missing or not HDF5 (naming the path);
    /// SchemaMismatch if /meta/schema_version is absent or not kSchemaVersion, or a column
    /// has the wrong shape.
    static RunFileReader open(const std::filesystem::path& path);

    RunFileReader(RunFileReader&&) noexcept;
    RunFileReader& operator=(RunFileReader&&) noexcept;
    RunFileReader(const RunFileReader&) = delete;
    RunFileReader& operator=(const RunFileReader&) = delete;
    ~RunFileReader();

    [[nodiscard]] const RunMeta& meta() const noexcept;
    /// /meta complete == 1: the writer reached close().
    [[nodiscard]] bool complete() const noexcept;
    /// /meta end_time (s): the run's end as given to close(), or as of the last flush.
    [[nodiscard]] double end_time() const noexcept;
    [[nodiscard]] const std::filesystem::path& path() const noexcept;

    /// Rows readable in every event column (the shortest column, should a crash have left them
    /// unequal).
    [[nodiscard]] std::uint64_t event_count() const noexcept;
    [[nodiscard]] bool has_ids() const noexcept;
    /// K of the time index (rows between entries).
    [[nodiscard]] std::uint64_t index_stride() const noexcept;
    /// Rows per chunk of the event columns.
    [[nodiscard]] std::uint64_t chunk_rows() const noexcept;
    /// The first row whose time is >= t (event_count() if none), found through the index and a
    /// scan of at most K + 1 rows.
    [[nodiscard]] std::uint64_t first_row_at_or_after(double t) const;

    /// Reads rows [row0, row0 + count) into `out` (replacing its contents).
    void read_events(std::uint64_t row0, std::size_t count, ColumnSet columns,
                     EventBatch& out) const;
    /// Calls `callback` with consecutive batches of at most `batch_rows` events holding exactly
    /// the events with t0 <= time < t1, in file order. Returns the number of events delivered.
    std::uint64_t for_each_batch(double t0, double t1, std::size_t batch_rows,
                                 const std::function<void(const EventBatch&)>& callback,
                                 ColumnSet columns = event_columns::all) const;
    /// The same events as for_each_batch(t0, t1, …, event_columns::analysis), delivered as
    /// columns read straight from the file (no per-event conversion, time read once): the fast
    /// path of file replay.
    std::uint64_t
    for_each_column_batch(double t0, double t1, std::size_t batch_rows,
                          const std::function<void(const EventColumnBatch&)>& callback) const;
    /// The same, but the callback may take the batch's contents (std::swap its vectors with
    /// others, e.g. recycled ones): the reader refills whatever it finds. For a reading thread
    /// that hands batches to another without copying them.
    std::uint64_t take_column_batches(double t0, double t1, std::size_t batch_rows,
                                      const std::function<void(EventColumnBatch&)>& callback) const;

    /// Reads the analysis columns (time, position, pair, energy) of rows [row0, row0 + count)
    /// into `out` (resized to count), checked as take_column_batches checks them, except that the
    /// order of the first time against the rows before row0 is the caller's to check. Unlike the
    /// rest of the reader, safe to call from several threads at once: columns stored raw or with
    /// LZ4 alone are read chunk by chunk and decoded on the calling thread, outside HDF5's
    /// library lock (other filters go through H5Dread, under it). Throws IoError past the end.
    void read_column_rows(std::uint64_t row0, std::size_t count, EventColumnBatch& out,
                          ColumnReadBuffers& buffers) const;

    [[nodiscard]] std::uint64_t frame_count() const noexcept;
    [[nodiscard]] std::vector<double> frame_times() const;
    /// Frame k (0-based); throws IoError past the end.
    [[nodiscard]] Frame read_frame(std::uint64_t k) const;
    [[nodiscard]] std::vector<LedgerRecord> ledger() const;

private:
    struct Impl;
    /// ConfigError for batch_rows == 0.
    void check_window_args(std::size_t batch_rows) const;
    explicit RunFileReader(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

} // namespace drumbeat::schema
