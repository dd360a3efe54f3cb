#pragma once
/// @file cached_binner.hpp
/// One Cartesian grid's sums over pieces of a cached run's grouped events (the query service's
/// repeated queries, CachedRun::replay), in one fused pass per event: the cell from the
/// per-axis bucket tables of PositionBuckets (Grid::cell_of from the float position where a
/// table cannot tell), then energy[cell] += e_k, events[cell] += 1. No compacted copy, no cell
/// array, no pair test (the caller hands over only the rows of the selected pair types): 14
/// bytes read per event (buckets, energy, and the row of the position when a bucket cannot tell).
///
/// Pieces and the sum order. The caller cuts the rows into pieces (CachedRun: the selected pair
/// types' rows of each window, cut at the multiples of kBlockRows); each piece's sums start from
/// zero, in the piece's row order, and the piece sums are added into the result in piece order,
/// whichever thread made them. A thread bins kStreams pieces at once, interleaved row by row:
/// their chains of additions are independent (consecutive events of a real run often fall into
/// the same cell, and one chain costs an addition's latency per event), each still in its own
/// row order. So the result is the same bit for bit for any thread count, and for one piece it
/// is the serial sum of those rows in row order.
#include "drumbeat/analyzer/grid.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace drumbeat::analyzer {

/// The cached grouped columns a CachedBinner reads: row k's buckets bucket[3k..3k+2], energy
/// energy[k], and position[3·row[k] ..] (the run's position column).
struct CachedRows {
    const float* position = nullptr;
    const std::uint32_t* row = nullptr;
    const std::uint16_t* bucket = nullptr;
    const float* energy = nullptr;
};

class CachedBinner {
public:
    /// 1 Mi rows: where CachedRun cuts a window's rows into pieces.
    static constexpr std::size_t kBlockRows = std::size_t{1} << 20;

    /// Rows [lo, hi) of the grouped columns; when `filtered`, only those whose row (in the
    /// run's columns) lies in [row_lo, row_hi) count (a window's edge through a block stored
    /// in spatial order, CachedRun).
    struct Range {
        std::size_t lo = 0;
        std::size_t hi = 0;
        bool filtered = false;
        std::uint32_t row_lo = 0;
        std::uint32_t row_hi = 0xffffffffu;
    };

    /// `lookup` from PositionBuckets::lookup(grid).
    CachedBinner(const Grid& grid, std::vector<std::uint32_t> lookup);

    /// Sums of the pieces into energy / events (resized to cells + 1: [cells] outside).
    void bin(const CachedRows& rows, const std::vector<Range>& pieces, unsigned threads,
             std::vector<double>& energy, std::vector<std::uint64_t>& events) const;

    /// Whether a window's rows are cut at the multiples of block_rows for a grid of `cells`
    /// cells: not when it has more than block_rows / 16 cells (adding its piece sums would cost
    /// more than the binning).
    [[nodiscard]] static bool cut_blocks(std::size_t cells, std::size_t block_rows) noexcept {
        return cells + 1 <= block_rows / 16;
    }

private:
    static constexpr std::size_t kStreams = 4; ///< pieces binned interleaved by one thread
    struct CellSum {
        double energy = 0.0;
        std::uint64_t events = 0;
    };
    void bin_streams(const CachedRows& rows, const std::array<Range, kStreams>& ranges,
                     const std::array<CellSum*, kStreams>& sums) const;

    const Grid* m_grid;
    std::vector<std::uint32_t> m_lookup;
};

} // namespace drumbeat::analyzer
