#pragma once
/// @file position_buckets.hpp
/// Each cached event's position coarsened per axis into one of kBuckets equal buckets between
/// the smallest and largest finite coordinate of the run, with the smallest and largest float
/// coordinate that fell into each bucket (the service's cached runs, CachedBinner).
///
/// A Cartesian grid's cell index splits per axis: cell = i·n_j·n_z + j·n_z + k, and each axis
/// index is a monotone function of that axis's coordinate alone (Grid: i = floor((x + D/2)/h)
/// clamped, outside beyond the tolerance). So when a bucket's smallest and largest coordinate
/// give the same axis index, every coordinate in the bucket does: lookup(grid) tabulates, per
/// bucket, the axis index times its stride, kOutside (the whole bucket lies beyond the grid on
/// one side) or kAmbiguous (a cell boundary runs through the bucket, or the bucket holds NaN or
/// ±∞: the bucket kBuckets). The sum of the three axes' entries is the exact cell when it is
/// below cell_count(), outside when below kAmbiguous, else the caller computes Grid::cell_of
/// from the float position: the table never changes a cell, it only spares most events the
/// arithmetic. 6 bytes per event plus 2 × 3 × kBuckets floats.
#include "drumbeat/analyzer/grid.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace drumbeat::analyzer {

class PositionBuckets {
public:
    static constexpr std::uint32_t kBuckets = 32768;      ///< finite buckets per axis
    static constexpr std::uint32_t kTable = kBuckets + 1; ///< entries per axis (+ non-finite)
    static constexpr std::uint32_t kOutside = 1u << 28;
    static constexpr std::uint32_t kAmbiguous = 1u << 30;
    /// Grids with at least this many cells are not tabulated (the codes would overlap).
    static constexpr std::int64_t kMaxCells = std::int64_t{1} << 27;

    PositionBuckets() = default;
    /// Buckets of the `n` positions position[3·rows[k] …] (x y z per event), k = 0 … n − 1.
    PositionBuckets(const float* position, const std::uint32_t* rows, std::size_t n);

    /// The buckets of event k (of rows[k]), x y z per event.
    [[nodiscard]] const std::uint16_t* buckets() const noexcept { return m_bucket.data(); }
    /// 3 × kTable entries (axis a from a·kTable) for a Cartesian grid with fewer than
    /// kMaxCells cells, as described above.
    [[nodiscard]] std::vector<std::uint32_t> lookup(const Grid& grid) const;
    /// Buffers of spatial_order and permute, kept between blocks (fresh pages cost a fault
    /// each).
    struct Scratch {
        std::vector<std::uint32_t> code;
        std::vector<std::uint32_t> next;
        std::vector<std::uint16_t> bucket;
    };
    /// Events lo … lo + n − 1 (n < 2^32) in spatial order: by the Morton (Z-order) code of the top
    /// kOrderBits bits of their three buckets (non-finite ones last on that axis), events with
    /// the same code in their present order (a stable sort). Written to `order` as offsets from
    /// lo.
    void spatial_order(std::size_t lo, std::size_t n, std::vector<std::uint32_t>& order,
                       Scratch& scratch) const;
    static constexpr std::uint32_t kOrderBits = 8; ///< 256 slabs per axis
    /// Reorders the buckets of events lo … lo + n − 1: event lo + k takes those of lo + order[k].
    void permute(std::size_t lo, const std::uint32_t* order, std::size_t n, Scratch& scratch);

    [[nodiscard]] std::size_t bytes() const noexcept;
    /// bytes() of n events.
    [[nodiscard]] static std::size_t bytes_for(std::size_t n) noexcept;

private:
    std::array<double, 3> m_lo{};    ///< smallest finite coordinate, m
    std::array<double, 3> m_scale{}; ///< buckets per m
    std::vector<std::uint16_t> m_bucket;
    std::vector<float> m_min; ///< 3 × kBuckets: smallest coordinate in each bucket
    std::vector<float> m_max; ///< largest
};

} // namespace drumbeat::analyzer
