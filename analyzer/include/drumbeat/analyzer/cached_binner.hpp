#pragma once
/// @file cached_binner.hpp
/// One Cartesian grid's sums over pieces of a cached run's grouped events (the query service's
/// repeated queries, CachedRun::replay), in one fused pass per event: the cell from the
/// per-axis bucket tables of PositionBuckets (Grid::cell_of from the float position where a
/// table cannot tell), then the energy and count added to the cell. No compacted copy, no cell
/// array, no pair test (the caller hands over only the rows of the selected pair types): 10
/// bytes read per event (buckets, energy; the row too in a filtered piece or when a bucket
/// cannot tell). In a piece in spatial order (Range::spatial), while consecutive rows fall into
/// one cell the cell's two sums stay in registers and are stored when the cell changes: the same
/// serial sum as adding to memory row by row, one load and store per run of rows (in file order
/// the cell changes at almost every row, and the sums are added in memory).
///
/// Pieces and the sum order. The caller cuts the rows into pieces (CachedRun); each piece's
/// sums start from zero, in the piece's row order (the rows of a filtered piece outside its row
/// range skipped), and the piece sums are added into the result in piece order, whichever
/// thread made them. A thread bins kStreams pieces at once, interleaved row by row: their chains
/// of additions are independent (one chain costs an addition's latency per event), each still
/// in its own row order. So the result is the same bit for bit for any thread count, and for one
/// piece it is the serial sum of those rows in row order.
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
    /// in spatial order, CachedRun). `spatial`: the rows are in spatial order (consecutive rows
    /// mostly in one cell: the cell's sums are kept in registers while it lasts).
    struct Range {
        std::size_t lo = 0;
        std::size_t hi = 0;
        bool filtered = false;
        bool spatial = false;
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
