#include "drumbeat/sim/neighbour_list.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/thread_range.hpp"
#include "drumbeat/sim/vector_capacity.hpp"
#include "hot_clones.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <omp.h>
#include <string>

namespace drumbeat::sim {

namespace {

/// The one pair criterion shared by build() and brute_force_pairs() (bit-identical results).
inline bool within_cutoff(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra, double rb,
                          double skin) {
    const double dx = b.x() - a.x();
    const double dy = b.y() - a.y();
    const double dz = b.z() - a.z();
    const double cut = (ra + rb) + skin;
    return dx * dx + dy * dy + dz * dz < cut * cut;
}

/// The same criterion with b's coordinates and radius packed as (x, y, z, r).
inline bool within_cutoff(const Eigen::Vector3d& a, const std::array<double, 4>& b, double ra,
                          double skin) {
    const double dx = b[0] - a.x();
    const double dy = b[1] - a.y();
    const double dz = b[2] - a.z();
    const double cut = (ra + b[3]) + skin;
    return dx * dx + dy * dy + dz * dz < cut * cut;
}

void check_inputs(std::span<const Eigen::Vector3d> x, std::span<const double> radius) {
    if (radius.size() != x.size()) {
        throw InternalError("neighbour list: " + std::to_string(radius.size()) + " radii for " +
                            std::to_string(x.size()) + " positions; the counts must be equal");
    }
    if (x.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
        throw InternalError("neighbour list: " + std::to_string(x.size()) +
                            " particles; at most 2^31 − 1 are supported");
    }
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (!x[i].allFinite()) {
            throw InternalError("neighbour list: particle " + std::to_string(i) +
                                " has a non-finite position");
        }
        if (!(radius[i] >= 0.0) || !std::isfinite(radius[i])) {
            throw InternalError("neighbour list: particle " + std::to_string(i) + " has radius " +
                                std::to_string(radius[i]) + "; radii must be finite and >= 0");
        }
    }
}

} // namespace

NeighbourList::NeighbourList(double skin) : m_skin(skin) {
    if (!(skin > 0.0) || !std::isfinite(skin)) {
        throw ConfigError("", "neighbour list skin is " + std::to_string(skin) +
                                  " m; it must be finite and > 0 (typically 0.1–0.3 of the "
                                  "smallest diameter)");
    }
}

bool NeighbourList::needs_rebuild(std::span<const Eigen::Vector3d> x) const {
    if (!built_for(x.size())) {
        return true;
    }
    const double limit2 = displacement_limit2(); // (skin/2)²
    const std::size_t n = x.size();
    const int threads = m_threads;
    // Runs every step: on the step's threads (no early exit; a rebuild step is rare).
    bool moved = false;
#pragma omp parallel for num_threads(threads) if (threads > 1) reduction(|| : moved)
    for (std::size_t i = 0; i < n; ++i) {
        moved = moved || (x[i] - m_x_at_build[i]).squaredNorm() > limit2;
    }
    return moved;
}

void NeighbourList::build(std::span<const Eigen::Vector3d> x, std::span<const double> radius,
                          std::span<const std::uint8_t> region) {
    check_inputs(x, radius);
    if (!region.empty() && region.size() != x.size()) {
        throw InternalError("neighbour list: a region of " + std::to_string(region.size()) +
                            " particles for " + std::to_string(x.size()));
    }
    const bool had_list = m_built;
    const bool previous_sorted = m_pairs_sorted;
    m_previous.swap(m_pairs); // the current list becomes the previous one
    m_x_at_build.resize(x.size());
    build_pairs(x, radius, region); // and copies x into m_x_at_build
    m_pairs_sorted = true;
    if (had_list) {
        merge_previous(m_previous, previous_sorted);
    } else {
        m_previous_index.assign(m_pairs.size(), -1);
    }
    m_built = true;
    ++m_builds;
}

namespace {

/// What the stencil scan reads: the particles, and the cell grid of build_pairs().
struct CellScan {
    std::span<const Eigen::Vector3d> x;
    std::span<const double> radius;
    const std::uint32_t* cell_of;
    const std::uint32_t* cell_start;
    const std::uint32_t* cell_items;
    const std::array<double, 4>* cell_xr;
    const std::uint8_t* region; ///< null: every particle
    std::array<std::size_t, 3> dims;
    double skin;
};

// The pairs (i, j > i) of particles [i0, i1), appended to `out` sorted by (i, j). The test
// of each stencil item is branch-free (every j is written, the count advances for the kept
// ones): about half the items fail j > i at random, which as a branch mispredicted often.
// Compiled for x86-64-v3 too (hot_clones.hpp): nothing may leave it by an exception, the first
// one is kept in `error`.
DRUMBEAT_HOT_CLONES
void scan_cells(const CellScan& g, std::size_t i0, std::size_t i1, std::vector<PairIJ>& out,
                std::exception_ptr& error) noexcept {
    try {
        const auto& dims = g.dims;
        const std::size_t plane = dims[0] * dims[1];
        const auto x = g.x;
        const auto radius = g.radius;
        std::vector<std::uint32_t> kept;
        for (std::size_t i = i0; i < i1; ++i) {
            if (g.region != nullptr && g.region[i] == 0) {
                continue;
            }
            const std::size_t c = g.cell_of[i];
            const std::size_t cz = c / plane;
            const std::size_t cy = (c % plane) / dims[0];
            const std::size_t cx = c % dims[0];
            const Eigen::Vector3d& xi = x[i];
            const double ri = radius[i];
            const auto self = static_cast<std::uint32_t>(i);
            std::size_t count = 0;
            for (std::size_t z = (cz == 0 ? 0 : cz - 1); z <= std::min(cz + 1, dims[2] - 1); ++z) {
                for (std::size_t y = (cy == 0 ? 0 : cy - 1); y <= std::min(cy + 1, dims[1] - 1);
                     ++y) {
                    const std::size_t row = (z * dims[1] + y) * dims[0];
                    const std::size_t x_lo = row + (cx == 0 ? 0 : cx - 1);
                    const std::size_t x_hi = row + std::min(cx + 1, dims[0] - 1);
                    // Cells x_lo..x_hi are contiguous, so their items are one contiguous range.
                    const std::uint32_t k_begin = g.cell_start[x_lo];
                    const std::uint32_t k_end = g.cell_start[x_hi + 1];
                    if (kept.size() < count + (k_end - k_begin)) {
                        kept.resize(2 * (count + (k_end - k_begin)));
                    }
                    std::uint32_t* to = kept.data();
                    for (std::uint32_t k = k_begin; k < k_end; ++k) {
                        const std::uint32_t j = g.cell_items[k];
                        to[count] = j;
                        count += static_cast<std::size_t>(
                            (j > self) & within_cutoff(xi, g.cell_xr[k], ri, g.skin));
                    }
                }
            }
            std::sort(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(count));
            for (std::size_t m = 0; m < count; ++m) {
                out.push_back({self, kept[m]});
            }
        }
    } catch (...) {
        error = std::current_exception();
    }
}

} // namespace

void NeighbourList::build_pairs(std::span<const Eigen::Vector3d> x, std::span<const double> radius,
                                std::span<const std::uint8_t> region) {
    m_last_cell_size = 0.0;
    const std::size_t n = x.size();
    const std::uint8_t* in = region.empty() ? nullptr : region.data();
    std::size_t first = 0; // the first particle of the region
    while (in != nullptr && first < n && in[first] == 0) {
        ++first;
    }
    if (n < 2 || first == n) {
        m_pairs.clear();
        std::copy(x.begin(), x.end(), m_x_at_build.begin());
        return;
    }
    // The region's box (the cells cover it alone); r_max over every particle, as without one.
    Eigen::Vector3d lo = x[first];
    Eigen::Vector3d hi = x[first];
    double r_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (in == nullptr || in[i] != 0) {
            lo = lo.cwiseMin(x[i]);
            hi = hi.cwiseMax(x[i]);
        }
        r_max = std::max(r_max, radius[i]);
    }
    // Cell edge >= the largest possible cutoff, so listed pairs are in adjacent cells.
    double cell = 2.0 * r_max + m_skin;
    const Eigen::Vector3d extent = hi - lo;
    const double max_cells = 8.0 * static_cast<double>(n) + 64.0;
    for (;;) {
        const double count = (std::floor(extent.x() / cell) + 1.0) *
                             (std::floor(extent.y() / cell) + 1.0) *
                             (std::floor(extent.z() / cell) + 1.0);
        if (count <= max_cells) {
            break;
        }
        cell *= std::max(1.01, std::cbrt(count / max_cells));
    }
    m_last_cell_size = cell;
    const std::array<std::size_t, 3> dims = {static_cast<std::size_t>(extent.x() / cell) + 1,
                                             static_cast<std::size_t>(extent.y() / cell) + 1,
                                             static_cast<std::size_t>(extent.z() / cell) + 1};
    const std::size_t n_cells = dims[0] * dims[1] * dims[2];
    const double inv_cell = 1.0 / cell;
    auto coord = [&](double v, double origin, std::size_t dim) {
        const auto c = static_cast<std::size_t>((v - origin) * inv_cell);
        return std::min(c, dim - 1);
    };

    // Counting sort of the particles by cell, items within a cell in increasing index. With
    // several threads each bins and places its own range of particles (the one it scans
    // below); thread t's items of a cell follow those of the threads before it, so the order
    // is the one-thread order.
    const int threads = m_threads;
    const auto n_threads = static_cast<std::size_t>(threads);
    m_cell_of.resize(n);
    m_cell_start.assign(n_cells + 1, 0);
    m_cell_counts.assign(n_threads * n_cells, 0);
    m_cell_items.resize(n);
    m_cell_xr.resize(n);
    sim::release_spare(m_cell_of); // (a decomposed rank's particles fall from N to its region's)
    sim::release_spare(m_cell_items);
    sim::release_spare(m_cell_xr);
    m_thread_pairs.resize(n_threads);
    m_part_offset.assign(n_threads + 1, 0);
    std::vector<std::exception_ptr> errors(n_threads + 1);
    const CellScan grid{x,
                        radius,
                        m_cell_of.data(),
                        m_cell_start.data(),
                        m_cell_items.data(),
                        m_cell_xr.data(),
                        in,
                        dims,
                        m_skin};
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
        const auto t = static_cast<std::size_t>(threads > 1 ? omp_get_thread_num() : 0);
        const auto [i0, i1] = thread_range(n, static_cast<int>(t), threads);
        std::uint32_t* count = m_cell_counts.data() + t * n_cells;
        for (std::size_t i = i0; i < i1; ++i) {
            if (in != nullptr && in[i] == 0) {
                continue;
            }
            const std::size_t c =
                (coord(x[i].z(), lo.z(), dims[2]) * dims[1] + coord(x[i].y(), lo.y(), dims[1])) *
                    dims[0] +
                coord(x[i].x(), lo.x(), dims[0]);
            m_cell_of[i] = static_cast<std::uint32_t>(c);
            ++count[c];
        }
#pragma omp barrier
#pragma omp single
        {
            // Cell starts, and each thread's first slot in each cell (replacing its count).
            std::uint32_t start = 0;
            for (std::size_t c = 0; c < n_cells; ++c) {
                m_cell_start[c] = start;
                for (std::size_t u = 0; u < n_threads; ++u) {
                    std::uint32_t& slot = m_cell_counts[u * n_cells + c];
                    const std::uint32_t items = slot;
                    slot = start;
                    start += items;
                }
            }
            m_cell_start[n_cells] = start;
        }
        // Items and their coordinates (x, y, z, r) in cell order, so that the stencil scan
        // streams contiguous memory.
        std::uint32_t* fill = count;
        for (std::size_t i = i0; i < i1; ++i) {
            if (in != nullptr && in[i] == 0) {
                continue;
            }
            const std::uint32_t slot = fill[m_cell_of[i]]++;
            m_cell_items[slot] = static_cast<std::uint32_t>(i);
            m_cell_xr[slot] = {x[i].x(), x[i].y(), x[i].z(), radius[i]};
        }
#pragma omp barrier
        // Threads scan their ranges of i; concatenated in order the list is the one-thread list.
        auto& part = threads > 1 ? m_thread_pairs[t].pairs : m_pairs;
        part.clear();
        scan_cells(grid, i0, i1, part, errors[t]);
        // Each thread also writes what the step's threads read of this build afterwards: the
        // positions of its particles (needs_rebuild, every step) and its part of the list.
        std::copy(x.begin() + static_cast<std::ptrdiff_t>(i0),
                  x.begin() + static_cast<std::ptrdiff_t>(i1),
                  m_x_at_build.begin() + static_cast<std::ptrdiff_t>(i0));
        if (threads > 1) {
#pragma omp barrier
#pragma omp single
            {
                try {
                    for (std::size_t u = 0; u < n_threads; ++u) {
                        m_part_offset[u + 1] = m_part_offset[u] + m_thread_pairs[u].pairs.size();
                    }
                    m_pairs.resize(m_part_offset[n_threads]); // value-initialises growth only
                } catch (...) {
                    errors[n_threads] = std::current_exception();
                }
            }
            if (!errors[n_threads]) {
                std::copy(part.begin(), part.end(),
                          m_pairs.begin() + static_cast<std::ptrdiff_t>(m_part_offset[t]));
            }
        }
    }
    for (const auto& error : errors) {
        if (error) {
            std::rethrow_exception(error);
        }
    }
}

void NeighbourList::merge_previous(const std::vector<PairIJ>& previous, bool previous_sorted) {
    m_previous_index.assign(m_pairs.size(), -1);
    m_sorted_previous.resize(previous.size());
    for (std::size_t k = 0; k < previous.size(); ++k) {
        m_sorted_previous[k] = static_cast<std::uint32_t>(k);
    }
    if (!previous_sorted) {
        std::sort(m_sorted_previous.begin(), m_sorted_previous.end(),
                  [&](std::uint32_t a, std::uint32_t b) { return previous[a] < previous[b]; });
    }
    std::size_t p = 0;
    for (std::size_t k = 0; k < m_pairs.size(); ++k) {
        while (p < previous.size() && previous[m_sorted_previous[p]] < m_pairs[k]) {
            ++p;
        }
        if (p == previous.size()) {
            break;
        }
        if (previous[m_sorted_previous[p]] == m_pairs[k]) {
            m_previous_index[k] = static_cast<std::int32_t>(m_sorted_previous[p]);
            ++p;
        }
    }
}

void NeighbourList::apply_permutation(std::span<const std::uint32_t> new_index_of_old) {
    if (!m_built) {
        return;
    }
    const std::size_t n = m_x_at_build.size();
    if (new_index_of_old.size() != n) {
        throw InternalError("NeighbourList::apply_permutation: permutation of size " +
                            std::to_string(new_index_of_old.size()) + " for " + std::to_string(n) +
                            " particles of the last build");
    }
    std::vector<char> seen(n, 0);
    for (const std::uint32_t v : new_index_of_old) {
        if (v >= n || seen[v] != 0) {
            throw InternalError("NeighbourList::apply_permutation: not a permutation of 0.." +
                                std::to_string(n) + "−1 (value " + std::to_string(v) + ")");
        }
        seen[v] = 1;
    }
    apply_selection(new_index_of_old, n); // (a permutation drops none)
}

void NeighbourList::apply_selection(std::span<const std::uint32_t> new_index_of_old,
                                    std::size_t kept) {
    if (!m_built) {
        return;
    }
    const std::size_t n = m_x_at_build.size();
    if (new_index_of_old.size() != n) {
        throw InternalError("NeighbourList::apply_selection: a selection of " +
                            std::to_string(new_index_of_old.size()) + " for " + std::to_string(n) +
                            " particles of the last build");
    }
    for (const PairIJ& pair : m_pairs) { // (refused before anything changes)
        if (new_index_of_old[pair.i] == kDropped || new_index_of_old[pair.j] == kDropped) {
            throw InternalError("NeighbourList::apply_selection: the pair (" +
                                std::to_string(pair.i) + ", " + std::to_string(pair.j) +
                                ") reaches a particle the selection drops");
        }
    }
    for (PairIJ& pair : m_pairs) {
        const std::uint32_t a = new_index_of_old[pair.i];
        const std::uint32_t b = new_index_of_old[pair.j];
        pair = a < b ? PairIJ{a, b} : PairIJ{b, a};
    }
    m_pairs_sorted = std::is_sorted(m_pairs.begin(), m_pairs.end());
    std::vector<Eigen::Vector3d> moved(kept);
    for (std::size_t old = 0; old < n; ++old) {
        if (new_index_of_old[old] != kDropped) {
            moved.at(new_index_of_old[old]) = m_x_at_build[old];
        }
    }
    m_x_at_build.swap(moved);
    m_previous.clear(); // (its labels are gone; the next build() does not read it)
}

void NeighbourList::append_build_positions(std::span<const Eigen::Vector3d> x) {
    if (m_built) {
        reserve_more(m_x_at_build, x.size());
        m_x_at_build.insert(m_x_at_build.end(), x.begin(), x.end());
    }
}

void NeighbourList::release_spare() {
    std::vector<PairIJ>().swap(m_previous);
    std::vector<std::uint32_t>().swap(m_sorted_previous);
    sim::release_spare(m_pairs);
    sim::release_spare(m_previous_index);
    for (ThreadPairs& t : m_thread_pairs) {
        std::vector<PairIJ>().swap(t.pairs);
    }
}

std::vector<PairIJ> brute_force_pairs(std::span<const Eigen::Vector3d> x,
                                      std::span<const double> radius, double skin) {
    check_inputs(x, radius);
    std::vector<PairIJ> out;
    for (std::size_t i = 0; i < x.size(); ++i) {
        for (std::size_t j = i + 1; j < x.size(); ++j) {
            if (within_cutoff(x[i], x[j], radius[i], radius[j], skin)) {
                out.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
            }
        }
    }
    return out;
}

} // namespace drumbeat::sim
