#pragma once
/// @file cached_run.hpp
/// A run file held in memory for the query service: the event columns the RRTE needs (time f8,
/// position f4×3, pair u1, total energy f4: 25 bytes per event), the frames, and the events
/// grouped by pair type (the row, u4, and the energy, f4) with the per-axis buckets of their
/// positions (PositionBuckets, 6 bytes): 39 bytes per event. A repeated query on another grid or
/// window costs one pass over the selected pair types' events in memory instead of a file read.
///
/// Order of the grouped rows. Each pair type's rows are in file order, except that every whole
/// block of sort_rows grouped rows (kSortRows, 1 Mi, at a multiple of it, inside one pair type)
/// is stored in spatial order (PositionBuckets::spatial_order: Z-order of the buckets, ties in
/// file order), so that binning it touches the cells a few at a time; per such block the first
/// and last row + 1 of its events in the columns are kept. A type's first and last partial block
/// stay in file order: a run with fewer than sort_rows events of a type has none reordered.
///
/// replay(), when every grid is Cartesian, bins each grid and window with a CachedBinner. The
/// pieces, in pair-type order: of a block in spatial order that the window's rows (found by
/// binary search on time in the columns) cover, the block; of one they cut, the block with the
/// row filter [first window row, last + 1); of the rows in file order, those in the window
/// (binary search on the row). Each is cut at the multiples of block_rows of the grouped rows
/// (CachedBinner::cut_blocks; without the cuts consecutive unfiltered pieces of one order are one).
/// Each piece is summed from zero in its stored order and the piece sums added in order, on up to
/// `threads` threads: the same bit for bit for any thread count. Without blocks in spatial order,
/// for one selected pair type and a window whose rows lie inside one block of block_rows, it equals
/// the file replay bit for bit; otherwise each cell's energy is a sum of piece sums in another
/// order, which differs from the file replay's serial sum by round-off only: both lie within (m −
/// 1)·2⁻⁵³·Σ e of the exact sum of the cell's m energies (e >= 0), and a double sum of float
/// energies is exact while they span fewer than about 2²⁹ (53 − 24 bits, less the bits of m).
/// Counts are exact. Otherwise (a cylindrical grid) it feeds the RegionAccumulator exactly what
/// FileSource::replay would: the events of the disjoint union of its windows in file order, in
/// batches, bit for bit the file replay. Frames whose time lies in a window go to the
/// accumulator either way.
#include "drumbeat/analyzer/cached_binner.hpp"
#include "drumbeat/analyzer/position_buckets.hpp"
#include "drumbeat/analyzer/region_accumulator.hpp"
#include "drumbeat/analyzer/time_window.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/run_meta.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace drumbeat::analyzer {

class CachedRun {
public:
    /// The blocks stored in spatial order: CachedBinner::kBlockRows (1 Mi) grouped rows.
    static constexpr std::size_t kSortRows = CachedBinner::kBlockRows;

    /// Reads `path` whole (IoError / SchemaMismatch from the schema reader).
    /// `sort_rows`: the grouped events of each pair type are stored in spatial order
    /// (PositionBuckets::spatial_order) in every whole block of sort_rows rows at a multiple of
    /// sort_rows (0: none); the service uses kSortRows.
    static CachedRun load(const std::filesystem::path& path, std::size_t sort_rows = kSortRows);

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
    /// The pieces of grid `cells`, window `w` for the selected pair types (see above).
    [[nodiscard]] std::vector<CachedBinner::Range>
    pieces(const TimeWindow& w, const std::array<std::uint8_t, 256>& selected, std::size_t cells,
           std::size_t block_rows) const;
    /// Groups the events by pair type and buckets their positions (after the columns are read).
    void group_events(std::size_t sort_rows);
    /// Stores the whole blocks of sort_rows rows in spatial order, on every core.
    void sort_blocks(std::size_t sort_rows);
    /// Whether grouped row k begins a block stored in spatial order.
    [[nodiscard]] bool sorted_at(std::size_t k) const noexcept {
        return m_sort_rows > 0 && k % m_sort_rows == 0 && k / m_sort_rows < m_block_rows.size() &&
               m_block_rows[k / m_sort_rows][1] > 0;
    }

    std::filesystem::path m_path;
    schema::RunMeta m_meta;
    bool m_complete = false;
    double m_end_time = 0.0;
    TimeWindow m_span;
    std::vector<double> m_time;                   ///< s
    std::vector<float> m_position;                ///< m, x y z per event
    std::vector<std::uint8_t> m_pair;             ///< pair index
    std::vector<float> m_energy;                  ///< J, the stored total
    bool m_grouped = false;                       ///< false for more than 2^32 - 1 events
    std::array<std::size_t, 257> m_group_begin{}; ///< rows of pair type p: [begin[p], begin[p+1])
    std::vector<std::uint32_t> m_group_row;       ///< the event's row in the columns above
    std::vector<float> m_group_energy;            ///< J
    PositionBuckets m_buckets;                    ///< of the grouped events
    std::size_t m_sort_rows = 0;                  ///< block of the spatial order (0: none)
    /// Per block of m_sort_rows grouped rows: the first row and the last row + 1 of its events
    /// in the columns when the block is stored in spatial order, else {0, 0}.
    std::vector<std::array<std::uint32_t, 2>> m_block_rows;
    std::vector<schema::Frame> m_frames;
};

} // namespace drumbeat::analyzer
