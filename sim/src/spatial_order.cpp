#include "drumbeat/sim/spatial_order.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace drumbeat::sim {

namespace {

constexpr std::uint32_t kMortonBits = 21; // 3 × 21 = 63 bits
constexpr double kMortonCells = static_cast<double>(1U << kMortonBits);

/// Spreads the low 21 bits of v so that bit b moves to bit 3b.
std::uint64_t spread_bits(std::uint64_t v) {
    v &= 0x1fffffULL;
    v = (v | (v << 32)) & 0x1f00000000ffffULL;
    v = (v | (v << 16)) & 0x1f0000ff0000ffULL;
    v = (v | (v << 8)) & 0x100f00f00f00f00fULL;
    v = (v | (v << 4)) & 0x10c30c30c30c30c3ULL;
    v = (v | (v << 2)) & 0x1249249249249249ULL;
    return v;
}

} // namespace

std::vector<std::uint32_t> spatial_order(std::span<const Eigen::Vector3d> x, double cell_size) {
    if (!(cell_size > 0.0) || !std::isfinite(cell_size)) {
        throw InternalError("spatial_order: cell size " + std::to_string(cell_size) +
                            " m; it must be finite and > 0");
    }
    const std::size_t n = x.size();
    std::vector<std::uint32_t> order(n);
    if (n == 0) {
        return order;
    }
    Eigen::Vector3d lo = x[0];
    Eigen::Vector3d hi = x[0];
    for (std::size_t i = 0; i < n; ++i) {
        if (!x[i].allFinite()) {
            throw InternalError("spatial_order: particle " + std::to_string(i) +
                                " has a non-finite position");
        }
        lo = lo.cwiseMin(x[i]);
        hi = hi.cwiseMax(x[i]);
    }
    const double extent = (hi - lo).maxCoeff();
    const double cell = std::max(cell_size, extent / (kMortonCells - 1.0));
    const double inv_cell = 1.0 / cell;
    const auto max_coord = static_cast<std::uint64_t>((1U << kMortonBits) - 1);
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
    for (std::size_t i = 0; i < n; ++i) {
        std::uint64_t key = 0;
        for (int a = 0; a < 3; ++a) {
            const auto c =
                std::min(max_coord, static_cast<std::uint64_t>((x[i][a] - lo[a]) * inv_cell));
            key |= spread_bits(c) << a;
        }
        keyed[i] = {key, static_cast<std::uint32_t>(i)};
    }
    std::sort(keyed.begin(), keyed.end()); // (key, old index): stable for equal keys
    for (std::size_t k = 0; k < n; ++k) {
        order[k] = keyed[k].second;
    }
    return order;
}

std::vector<std::uint32_t> new_index_of_old(std::span<const std::uint32_t> order) {
    const std::size_t n = order.size();
    constexpr auto kUnset = static_cast<std::uint32_t>(-1);
    std::vector<std::uint32_t> inverse(n, kUnset);
    for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t old = order[k];
        if (old >= n || inverse[old] != kUnset) {
            throw InternalError("new_index_of_old: `order` is not a permutation of 0.." +
                                std::to_string(n) + "−1 (value " + std::to_string(old) +
                                " at position " + std::to_string(k) + ")");
        }
        inverse[old] = static_cast<std::uint32_t>(k);
    }
    return inverse;
}

} // namespace drumbeat::sim
