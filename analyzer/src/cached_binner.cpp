#include "drumbeat/analyzer/cached_binner.hpp"

#include "drumbeat/analyzer/position_buckets.hpp"
#include "worker_threads.hpp"

#include <algorithm>
#include <condition_variable>
#include <mutex>

namespace drumbeat::analyzer {

CachedBinner::CachedBinner(const Grid& grid, std::vector<std::uint32_t> lookup)
    : m_grid(&grid), m_lookup(std::move(lookup)) {}

namespace {

/// The streams' rows interleaved row by row: each stream's sums still in its own row order, the
/// chains of additions of different streams independent. With `Filter`, a row k counts only
/// when row[k] lies in its range's [row_lo, row_hi).
template <bool Filter, bool Runs, class Sum, std::size_t S>
void bin_interleaved(const Grid& grid, const std::uint32_t* lookup, const CachedRows& rows,
                     const std::array<CachedBinner::Range, S>& ranges,
                     const std::array<Sum*, S>& sums) {
    const auto cells = static_cast<std::uint32_t>(grid.cell_count());
    const std::uint32_t* lx = lookup;
    const std::uint32_t* ly = lx + PositionBuckets::kTable;
    const std::uint32_t* lz = ly + PositionBuckets::kTable;
    const std::uint16_t* q = rows.bucket;
    const float* e = rows.energy;
    // Each stream's current cell's sums are held in registers while its rows stay in that cell
    // (a block in spatial order has runs of rows in one cell): the same serial sum per cell in
    // row order, one load and store per run instead of per row.
    struct Run {
        std::uint32_t cell;
        double energy;
        std::uint64_t events;
    };
    const auto add_row = [&](std::size_t k, Sum* sum, Run& run, const CachedBinner::Range& r) {
        if constexpr (Filter) {
            if (rows.row[k] < r.row_lo || rows.row[k] >= r.row_hi) {
                return;
            }
        }
        std::uint32_t c = lx[q[3 * k]] + ly[q[3 * k + 1]] + lz[q[3 * k + 2]];
        if (c >= cells) [[unlikely]] {
            if (c >= PositionBuckets::kAmbiguous) {
                const float* x = &rows.position[3 * std::size_t{rows.row[k]}];
                const std::int32_t exact = grid.cell_of(x[0], x[1], x[2]);
                c = exact < 0 ? cells : static_cast<std::uint32_t>(exact);
            } else {
                c = cells; // outside
            }
        }
        if constexpr (Runs) {
            if (c != run.cell) {
                sum[run.cell].energy = run.energy;
                sum[run.cell].events = run.events;
                run = {c, sum[c].energy, sum[c].events};
            }
            run.energy += static_cast<double>(e[k]);
            ++run.events;
        } else {
            sum[c].energy += static_cast<double>(e[k]);
            ++sum[c].events;
        }
    };
    std::array<Run, S> runs{};
    for (std::size_t s = 0; s < S; ++s) {
        runs[s] = {cells, sums[s][cells].energy, sums[s][cells].events};
    }
    std::size_t common = ranges[0].hi - ranges[0].lo;
    for (std::size_t s = 1; s < S; ++s) {
        common = std::min(common, ranges[s].hi - ranges[s].lo);
    }
    static_assert(S == 4);
    std::size_t k0 = ranges[0].lo;
    std::size_t k1 = ranges[1].lo;
    std::size_t k2 = ranges[2].lo;
    std::size_t k3 = ranges[3].lo;
    Sum* s0 = sums[0];
    Sum* s1 = sums[1];
    Sum* s2 = sums[2];
    Sum* s3 = sums[3];
    Run u0 = runs[0];
    Run u1 = runs[1];
    Run u2 = runs[2];
    Run u3 = runs[3];
    for (const std::size_t end = k0 + common; k0 < end; ++k0, ++k1, ++k2, ++k3) {
        add_row(k0, s0, u0, ranges[0]);
        add_row(k1, s1, u1, ranges[1]);
        add_row(k2, s2, u2, ranges[2]);
        add_row(k3, s3, u3, ranges[3]);
    }
    runs = {u0, u1, u2, u3};
    // The rest of the longer streams, two at a time while two have rows left (a lone chain of
    // additions waits on each), each stream's state in locals.
    std::array<std::size_t, S> next{k0, k1, k2, k3};
    for (;;) {
        std::size_t a = S;
        std::size_t b = S;
        for (std::size_t s = 0; s < S; ++s) {
            if (next[s] < ranges[s].hi) {
                (a == S ? a : b) = s;
                if (b != S) {
                    break;
                }
            }
        }
        if (a == S) {
            break;
        }
        Run ua = runs[a];
        std::size_t ka = next[a];
        if (b == S) {
            for (; ka < ranges[a].hi; ++ka) {
                add_row(ka, sums[a], ua, ranges[a]);
            }
        } else {
            Run ub = runs[b];
            std::size_t kb = next[b];
            const std::size_t m = std::min(ranges[a].hi - ka, ranges[b].hi - kb);
            for (const std::size_t end = ka + m; ka < end; ++ka, ++kb) {
                add_row(ka, sums[a], ua, ranges[a]);
                add_row(kb, sums[b], ub, ranges[b]);
            }
            runs[b] = ub;
            next[b] = kb;
        }
        runs[a] = ua;
        next[a] = ka;
    }
    for (std::size_t s = 0; s < S; ++s) {
        if constexpr (Runs) {
            sums[s][runs[s].cell].energy = runs[s].energy;
            sums[s][runs[s].cell].events = runs[s].events;
        }
    }
}

} // namespace

void CachedBinner::bin_streams(const CachedRows& rows, const std::array<Range, kStreams>& ranges,
                               const std::array<CellSum*, kStreams>& sums) const {
    const auto any = [&](auto flag) { return std::any_of(ranges.begin(), ranges.end(), flag); };
    const bool filter = any([](const Range& r) { return r.filtered; });
    const bool runs = any([](const Range& r) { return r.spatial; });
    const Grid& g = *m_grid;
    const std::uint32_t* l = m_lookup.data();
    if (filter) {
        runs ? bin_interleaved<true, true>(g, l, rows, ranges, sums)
             : bin_interleaved<true, false>(g, l, rows, ranges, sums);
    } else {
        runs ? bin_interleaved<false, true>(g, l, rows, ranges, sums)
             : bin_interleaved<false, false>(g, l, rows, ranges, sums);
    }
}

void CachedBinner::bin(const CachedRows& rows, const std::vector<Range>& pieces, unsigned threads,
                       std::vector<double>& energy, std::vector<std::uint64_t>& events) const {
    const auto slots = static_cast<std::size_t>(m_grid->cell_count()) + 1;
    energy.assign(slots, 0.0);
    events.assign(slots, 0);
    const std::size_t n = pieces.size();
    if (n == 0) {
        return;
    }
    constexpr std::size_t S = kStreams;
    const std::size_t groups = (n + S - 1) / S;
    const std::size_t workers = std::clamp<std::size_t>(threads, 1, groups);
    // Worker t takes groups t, t + workers, … of S consecutive pieces, bins the S pieces
    // interleaved, each into its own sums from zero, then adds each piece's sums into the
    // result when its turn comes: the pieces are added in piece order.
    std::mutex mutex;
    std::condition_variable turn;
    std::size_t next = 0; // the piece to add next
    const auto work = [&](std::size_t t) {
        std::vector<CellSum> part(S * slots);
        for (std::size_t g = t; g < groups; g += workers) {
            if (g != t) {
                std::fill(part.begin(), part.end(), CellSum{});
            }
            std::array<Range, S> ranges{};
            std::array<CellSum*, S> sums{};
            for (std::size_t s = 0; s < S; ++s) {
                ranges[s] = g * S + s < n ? pieces[g * S + s] : Range{};
                sums[s] = &part[s * slots];
            }
            bin_streams(rows, ranges, sums);
            for (std::size_t s = 0; s < S && g * S + s < n; ++s) {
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
    run_workers(workers, work);
}

} // namespace drumbeat::analyzer
