#include "drumbeat/analyzer/cached_binner.hpp"

#include "drumbeat/analyzer/position_buckets.hpp"

#include <algorithm>
#include <bit>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace drumbeat::analyzer {

CachedBinner::CachedBinner(const Grid& grid, std::vector<std::uint32_t> lookup,
                           const std::array<std::uint8_t, 256>& selected)
    : m_grid(&grid), m_lookup(std::move(lookup)), m_selected(selected) {}

std::size_t CachedBinner::blocks_of(std::size_t cells, std::size_t block_rows) noexcept {
    return cells + 1 > block_rows / 16 ? 0 : block_rows;
}

template <std::size_t S>
void CachedBinner::bin_streams(const CachedRows& rows, const std::array<Range, S>& ranges,
                               const std::array<CellSum*, S>& sums) const {
    const Grid& grid = *m_grid;
    const auto cells = static_cast<std::uint32_t>(grid.cell_count());
    const std::uint32_t* lx = m_lookup.data();
    const std::uint32_t* ly = lx + PositionBuckets::kTable;
    const std::uint32_t* lz = ly + PositionBuckets::kTable;
    const std::uint16_t* q = rows.bucket;
    const float* e = rows.energy;
    const std::uint8_t* pair = rows.pair;
    const auto add_row = [&](std::size_t k, CellSum* sum) {
        std::uint32_t c = lx[q[3 * k]] + ly[q[3 * k + 1]] + lz[q[3 * k + 2]];
        if (c >= cells) [[unlikely]] {
            if (c >= PositionBuckets::kAmbiguous) {
                const float* x = &rows.position[3 * k];
                const std::int32_t exact = grid.cell_of(x[0], x[1], x[2]);
                c = exact < 0 ? cells : static_cast<std::uint32_t>(exact);
            } else {
                c = cells; // outside
            }
        }
        // Branch-free selection: the energy's bits masked to +0.0 when the pair is not selected.
        const std::uint64_t s = m_selected[pair[k]];
        const double add = std::bit_cast<double>(
            std::bit_cast<std::uint64_t>(static_cast<double>(e[k])) & (0 - s));
        sum[c].energy += add;
        sum[c].events += s;
    };
    std::size_t common = ranges[0].hi - ranges[0].lo;
    for (std::size_t s = 1; s < S; ++s) {
        common = std::min(common, ranges[s].hi - ranges[s].lo);
    }
    // The streams interleaved row by row: each stream's sums still in its own row order, the
    // chains of additions of different streams independent.
    static_assert(S == 4);
    std::size_t k0 = ranges[0].lo;
    std::size_t k1 = ranges[1].lo;
    std::size_t k2 = ranges[2].lo;
    std::size_t k3 = ranges[3].lo;
    CellSum* s0 = sums[0];
    CellSum* s1 = sums[1];
    CellSum* s2 = sums[2];
    CellSum* s3 = sums[3];
    for (const std::size_t end = k0 + common; k0 < end; ++k0, ++k1, ++k2, ++k3) {
        add_row(k0, s0);
        add_row(k1, s1);
        add_row(k2, s2);
        add_row(k3, s3);
    }
    for (std::size_t s = 0; s < S; ++s) {
        for (std::size_t k = ranges[s].lo + common; k < ranges[s].hi; ++k) {
            add_row(k, sums[s]);
        }
    }
}

void CachedBinner::bin(const CachedRows& rows, std::size_t lo, std::size_t hi, unsigned threads,
                       std::size_t block_rows, std::vector<double>& energy,
                       std::vector<std::uint64_t>& events) const {
    const auto slots = static_cast<std::size_t>(m_grid->cell_count()) + 1;
    energy.assign(slots, 0.0);
    events.assign(slots, 0);
    if (hi <= lo) {
        return;
    }
    const std::size_t b_rows = blocks_of(slots - 1, std::max<std::size_t>(block_rows, 1));
    const std::size_t first = b_rows == 0 ? 0 : lo / b_rows;
    const std::size_t blocks = b_rows == 0 ? 1 : (hi - 1) / b_rows - first + 1;
    const auto range_of = [&](std::size_t b) {
        if (blocks == 1) {
            return Range{lo, hi};
        }
        const std::size_t b0 = (first + b) * b_rows;
        return Range{std::max(lo, b0), std::min(hi, b0 + b_rows)};
    };
    constexpr std::size_t S = kStreams;
    const std::size_t groups = (blocks + S - 1) / S;
    const std::size_t workers = std::clamp<std::size_t>(threads, 1, groups);
    // Worker t takes groups t, t + workers, … of S consecutive blocks, bins the S blocks
    // interleaved, each into its own sums from zero, then adds each block's sums into the
    // result when its turn comes: the blocks are added in block order.
    std::mutex mutex;
    std::condition_variable turn;
    std::size_t next = 0; // the block to add next
    const auto work = [&](std::size_t t) {
        std::vector<CellSum> part(S * slots);
        std::vector<CellSum> empty(1);
        for (std::size_t g = t; g < groups; g += workers) {
            std::fill(part.begin(), part.end(), CellSum{});
            std::array<Range, S> ranges{};
            std::array<CellSum*, S> sums{};
            for (std::size_t s = 0; s < S; ++s) {
                const std::size_t b = g * S + s;
                ranges[s] = b < blocks ? range_of(b) : Range{0, 0};
                sums[s] = &part[s * slots];
            }
            bin_streams<S>(rows, ranges, sums);
            for (std::size_t s = 0; s < S && g * S + s < blocks; ++s) {
                std::unique_lock lock(mutex);
                turn.wait(lock, [&] { return next == g * S + s; });
                const CellSum* p = sums[s];
                for (std::size_t c = 0; c < slots; ++c) {
                    energy[c] += p[c].energy;
                    events[c] += p[c].events;
                }
                ++next;
                turn.notify_all();
            }
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < workers; ++t) {
        pool.emplace_back(work, t);
    }
    work(0);
    for (auto& th : pool) {
        th.join();
    }
}

} // namespace drumbeat::analyzer
