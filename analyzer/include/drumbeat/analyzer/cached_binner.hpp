#pragma once
/// @file cached_binner.hpp
/// One Cartesian grid's sums over a row range of a cached run (the query service's repeated
/// queries, CachedRun::replay), in one fused pass per event: the cell from the per-axis bucket
/// tables of PositionBuckets (Grid::cell_of from the float position where a table cannot tell),
/// then, branch-free for the pair selection,
///   energy[cell] += selected ? e_k : 0,   events[cell] += selected
/// (adding +0.0 leaves a sum that starts at +0.0 bit for bit unchanged). No compacted copy, no
/// cell array: about 11 bytes read per event (buckets, pair, energy).
///
/// Blocks, threads and the sum order. The rows are cut into blocks at the multiples of
/// block_rows (from row 0 of the run, so the cut does not depend on the query); each block's
/// sums start from zero, in the block's row order, and the block sums are added into the result
/// in block order. A thread bins kStreams blocks at once, interleaved row by row: their chains
/// of additions are independent (consecutive events of a real run often fall into the same
/// cell, and one chain costs an addition's latency per event), each still in its own row order.
/// So the result is the same bit for bit for any thread count; for a range inside one block it
/// equals the serial replay (RegionAccumulator, FileSource) bit for bit, and for a longer one
/// each cell's energy is the sum of its block sums, which differs from the serial sum by
/// round-off only: both lie within (m − 1)·2⁻⁵³·Σ e of the exact sum of the cell's m energies
/// (e > 0), and a double sum of float energies is exact as long as the energies span fewer than
/// about 2^29 (53 − 24 bits, less the bits of m). Counts are exact. A grid with more than
/// block_rows / 16 cells is binned in one serial pass (blocks_of), bit for bit the serial replay.
#include "drumbeat/analyzer/grid.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace drumbeat::analyzer {

/// The cached columns a CachedBinner reads (row k: position[3k..3k+2], bucket[3k..3k+2]).
struct CachedRows {
    const float* position = nullptr;
    const std::uint16_t* bucket = nullptr;
    const std::uint8_t* pair = nullptr;
    const float* energy = nullptr;
};

class CachedBinner {
public:
    /// 1 Mi rows: a window inside one block answers as the serial replay, bit for bit.
    static constexpr std::size_t kBlockRows = std::size_t{1} << 20;

    /// `lookup` from PositionBuckets::lookup(grid); `selected[p]` 1 for selected pair p.
    CachedBinner(const Grid& grid, std::vector<std::uint32_t> lookup,
                 const std::array<std::uint8_t, 256>& selected);

    /// Sums of rows [lo, hi) into energy / events (resized to cells + 1: [cells] outside).
    void bin(const CachedRows& rows, std::size_t lo, std::size_t hi, unsigned threads,
             std::size_t block_rows, std::vector<double>& energy,
             std::vector<std::uint64_t>& events) const;

    /// The block rows used for a grid of `cells` cells: block_rows, or 0 (one serial pass, no
    /// blocks) when the grid has more than block_rows / 16 cells (adding its block sums would
    /// cost more than the binning).
    [[nodiscard]] static std::size_t blocks_of(std::size_t cells, std::size_t block_rows) noexcept;

private:
    static constexpr std::size_t kStreams = 4; ///< blocks binned interleaved by one thread
    struct Range {
        std::size_t lo = 0;
        std::size_t hi = 0;
    };
    struct CellSum {
        double energy = 0.0;
        std::uint64_t events = 0;
    };
    template <std::size_t S>
    void bin_streams(const CachedRows& rows, const std::array<Range, S>& ranges,
                     const std::array<CellSum*, S>& sums) const;

    const Grid* m_grid;
    std::vector<std::uint32_t> m_lookup;
    std::array<std::uint8_t, 256> m_selected;
};

} // namespace drumbeat::analyzer
