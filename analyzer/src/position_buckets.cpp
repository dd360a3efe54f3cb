#include "drumbeat/analyzer/position_buckets.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace drumbeat::analyzer {

PositionBuckets::PositionBuckets(const float* position, const std::uint32_t* rows, std::size_t n)
    : m_bucket(3 * n), m_min(3 * kBuckets, std::numeric_limits<float>::infinity()),
      m_max(3 * kBuckets, -std::numeric_limits<float>::infinity()) {
    // The extremes in file order (they do not depend on the order), then the buckets of the
    // three axes in one pass over the rows.
    std::array<float, 3> lo{};
    std::array<float, 3> hi{};
    lo.fill(std::numeric_limits<float>::infinity());
    hi.fill(-std::numeric_limits<float>::infinity());
    for (std::size_t k = 0; k < 3 * n; k += 3) {
        for (std::size_t a = 0; a < 3; ++a) {
            const float v = position[k + a];
            if (std::isfinite(v)) {
                lo[a] = std::min(lo[a], v);
                hi[a] = std::max(hi[a], v);
            }
        }
    }
    for (std::size_t a = 0; a < 3; ++a) {
        m_lo[a] = lo[a] <= hi[a] ? static_cast<double>(lo[a]) : 0.0;
        m_scale[a] = lo[a] < hi[a]
                         ? kBuckets / (static_cast<double>(hi[a]) - static_cast<double>(lo[a]))
                         : 0.0;
    }
    for (std::size_t k = 0; k < n; ++k) {
        const float* x = &position[3 * std::size_t{rows[k]}];
        for (std::size_t a = 0; a < 3; ++a) {
            const float v = x[a];
            std::uint32_t q = kBuckets; // NaN, ±inf
            if (std::isfinite(v)) {
                const double u = (static_cast<double>(v) - m_lo[a]) * m_scale[a];
                q = std::min<std::uint32_t>(static_cast<std::uint32_t>(u), kBuckets - 1);
                float& mn = m_min[a * kBuckets + q];
                float& mx = m_max[a * kBuckets + q];
                mn = std::min(mn, v);
                mx = std::max(mx, v);
            }
            m_bucket[3 * k + a] = static_cast<std::uint16_t>(q);
        }
    }
}

std::vector<std::uint32_t> PositionBuckets::lookup(const Grid& grid) const {
    std::vector<std::uint32_t> table(3 * kTable, kAmbiguous);
    if (grid.kind() != GridKind::cartesian || grid.cell_count() >= kMaxCells) {
        return table;
    }
    const double centre[3] = {0.0, 0.0, 0.5 * grid.length()}; // inside the grid on every axis
    const std::uint32_t stride[3] = {static_cast<std::uint32_t>(grid.n_j() * grid.n_z()),
                                     static_cast<std::uint32_t>(grid.n_z()), 1u};
    for (std::size_t a = 0; a < 3; ++a) {
        // The axis index of coordinate v (the other two at the centre), −1 when outside.
        const auto axis_index = [&](double v) {
            double p[3] = {centre[0], centre[1], centre[2]};
            p[a] = v;
            const std::int32_t c = grid.cell_of(p[0], p[1], p[2]);
            if (c < 0) {
                return -1;
            }
            return a == 0 ? grid.i_of(c) : (a == 1 ? grid.j_of(c) : grid.k_of(c));
        };
        for (std::uint32_t q = 0; q < kBuckets; ++q) {
            const double lo = m_min[a * kBuckets + q];
            const double hi = m_max[a * kBuckets + q];
            if (!(lo <= hi)) {
                continue; // empty: never looked up
            }
            const int i_lo = axis_index(lo);
            const int i_hi = axis_index(hi);
            std::uint32_t& entry = table[a * kTable + q];
            if (i_lo != i_hi) {
                continue; // a boundary inside the bucket
            }
            if (i_lo >= 0) {
                entry = static_cast<std::uint32_t>(i_lo) * stride[a];
            } else if ((lo < centre[a]) == (hi < centre[a])) {
                entry = kOutside; // beyond the grid, both ends on the same side
            }
        }
    }
    return table;
}

void PositionBuckets::spatial_order(std::size_t lo, std::size_t n,
                                    std::vector<std::uint32_t>& order, Scratch& scratch) const {
    static_assert(kBuckets >> (15 - kOrderBits) == 1u << kOrderBits);
    // The code's bits: bit b of axis a at 3b + a. Two passes of a stable counting sort (the low
    // and the high 12 bits of the 24-bit code).
    const auto spread = [](std::uint32_t v) {
        std::uint32_t out = 0;
        for (std::uint32_t b = 0; b < kOrderBits; ++b) {
            out |= ((v >> b) & 1u) << (3 * b);
        }
        return out;
    };
    std::array<std::uint32_t, (1u << kOrderBits)> spread_of{};
    for (std::uint32_t v = 0; v < spread_of.size(); ++v) {
        spread_of[v] = spread(v);
    }
    const std::uint16_t* q = &m_bucket[3 * lo];
    std::vector<std::uint32_t>& code = scratch.code;
    code.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        std::uint32_t c = 0;
        for (std::uint32_t a = 0; a < 3; ++a) {
            const std::uint32_t top =
                std::min<std::uint32_t>(q[3 * k + a] >> (15 - kOrderBits), (1u << kOrderBits) - 1);
            c |= spread_of[top] << a;
        }
        code[k] = c;
    }
    constexpr std::uint32_t kDigit = 3 * kOrderBits / 2;
    order.resize(n);
    std::vector<std::uint32_t>& next = scratch.next;
    next.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        order[k] = static_cast<std::uint32_t>(k);
    }
    std::vector<std::uint32_t> count(std::size_t{1} << kDigit);
    for (const std::uint32_t shift : {0u, kDigit}) {
        std::fill(count.begin(), count.end(), 0u);
        for (std::size_t k = 0; k < n; ++k) {
            ++count[(code[k] >> shift) & ((1u << kDigit) - 1)];
        }
        std::uint32_t at = 0;
        for (auto& c : count) {
            at += std::exchange(c, at);
        }
        for (const std::uint32_t k : order) {
            next[count[(code[k] >> shift) & ((1u << kDigit) - 1)]++] = k;
        }
        order.swap(next);
    }
}

void PositionBuckets::permute(std::size_t lo, const std::uint32_t* order, std::size_t n,
                              Scratch& scratch) {
    std::vector<std::uint16_t>& old = scratch.bucket;
    old.assign(m_bucket.begin() + static_cast<std::ptrdiff_t>(3 * lo),
               m_bucket.begin() + static_cast<std::ptrdiff_t>(3 * (lo + n)));
    for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t a = 0; a < 3; ++a) {
            m_bucket[3 * (lo + k) + a] = old[3 * std::size_t{order[k]} + a];
        }
    }
}

std::size_t PositionBuckets::bytes() const noexcept {
    return m_bucket.size() * sizeof(std::uint16_t) + (m_min.size() + m_max.size()) * sizeof(float);
}

std::size_t PositionBuckets::bytes_for(std::size_t n) noexcept {
    return 3 * n * sizeof(std::uint16_t) + 6 * std::size_t{kBuckets} * sizeof(float);
}

} // namespace drumbeat::analyzer
