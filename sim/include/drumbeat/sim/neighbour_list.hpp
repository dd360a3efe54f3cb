#pragma once
/// @file neighbour_list.hpp
/// Verlet (skin) neighbour list for spheres, built from a uniform cell grid (docs/DESIGN.md §4
/// "Neighbours").
///
/// Definition. A pair (i, j), i < j, is in the list when
///     |x_i − x_j|² < (r_i + r_j + s)²        (s = skin, m)
/// evaluated in double precision exactly as written (the same expression in build() and in
/// brute_force_pairs(), so both give identical lists even for pairs on the cutoff).
/// The list is a half list (Newton's third law is applied by the force loop), sorted by (i, j).
///
/// Build. Cells of edge c >= 2·r_max + s cover the particles' bounding box (no fixed domain);
/// every listed pair then lies in the same or in adjacent cells (27-cell stencil). Particles are
/// binned by a counting sort; each particle i scans its stencil for j > i, and its pairs are sorted
/// by j before appending, so the output is sorted by (i, j) without a global sort. O(N) time and
/// memory for bounded densities; the grid is coarsened if the box is so sparse that it would have
/// more than 8 cells per particle (one far-away particle must not blow up memory).
///
/// Rebuild trigger. The list stays valid (contains every pair with |x_i − x_j| < r_i + r_j) as long
/// as no particle has moved more than s/2 since the last build; needs_rebuild() checks exactly that
/// (LAMMPS `neigh_modify check yes`).
///
/// Contact history. previous_index()[k] is, for pair k of the current list, the index of the same
/// (i, j) in the list of the previous build (as pairs() returned it, see apply_permutation), or −1
/// for a new pair. It is computed at build time by a merge of the two sorted lists (O(P)), so the
/// force loop indexes per-pair history by k without any hash lookup (docs/DESIGN.md §4).
#include "drumbeat/sim/pair_ij.hpp"

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace drumbeat::sim {

class SimulationCheckpoint;

class NeighbourList {
public:
    friend class SimulationCheckpoint; ///< saves and restores the state (simulation_checkpoint.hpp)
    /// skin: m, finite and > 0; throws ConfigError otherwise.
    explicit NeighbourList(double skin);

    /// True before the first build, when the particle count changed since the last build, and
    /// whenever some particle has moved more than skin/2 since the last build.
    [[nodiscard]] bool needs_rebuild(std::span<const Eigen::Vector3d> x) const;

    /// The pieces of needs_rebuild() for a caller that moves the particles itself and checks the
    /// displacement in the same pass: whether the last build was for n particles, the positions
    /// of that build, and the squared displacement (m²) beyond which the list is stale.
    [[nodiscard]] bool built_for(std::size_t n) const {
        return m_built && n == m_x_at_build.size();
    }
    [[nodiscard]] std::span<const Eigen::Vector3d> build_positions() const { return m_x_at_build; }
    [[nodiscard]] double displacement_limit2() const { return 0.25 * m_skin * m_skin; }

    /// Rebuilds the list from positions x (m) and radii (m); radius.size() must equal x.size()
    /// (InternalError otherwise, also for non-finite positions or negative radii). Moves the
    /// current list to "previous" and fills previous_index().
    /// `region` (by particle, or empty: every particle): only the pairs of two particles with
    /// region[i] ≠ 0 are listed (a rank's slab and its halo, docs/MPI.md); the list is then the
    /// whole list's pairs of those particles, in the same (i, j) order. The positions of the
    /// build are kept for every particle.
    void build(std::span<const Eigen::Vector3d> x, std::span<const double> radius,
               std::span<const std::uint8_t> region = {});

    /// The pairs of the last build, sorted by (i, j); after apply_permutation() the same pairs
    /// relabelled into the new indices, in the same order (so history arrays stay aligned).
    [[nodiscard]] std::span<const PairIJ> pairs() const { return m_pairs; }

    /// The list before the last build(), as pairs() returned it then (what previous_index()
    /// refers to); empty before the second build.
    [[nodiscard]] std::span<const PairIJ> previous_pairs() const { return m_previous; }

    /// For each pair k of the current list, the index of the same (i, j) in the previous list, or
    /// −1 (new pair). Empty before the first build; all −1 after the first build.
    [[nodiscard]] std::span<const std::int32_t> previous_index() const { return m_previous_index; }

    /// Relabels the stored list (and the positions of the last build used by needs_rebuild())
    /// after the caller re-sorted its particles: particle `old` is now particle
    /// new_index_of_old[old]. Each pair keeps its position k in pairs(), with (i, j) swapped where
    /// needed so that i < j; the next build() merges against this relabelled list (sorting it
    /// internally), so previous_index() keeps referring to the caller's history arrays.
    /// new_index_of_old must be a permutation of 0..n−1 with n the particle count of the last
    /// build (InternalError otherwise). No-op before the first build.
    void apply_permutation(std::span<const std::uint32_t> new_index_of_old);
    /// The particles of a selection kept (a decomposed rank's arrays cut to its list region):
    /// new_index_of_old[i] is particle i's new index in [0, kept), or kDropped; the pairs (none
    /// may reach a dropped particle: InternalError) are relabelled in place, in the same order,
    /// and the build positions follow. No-op before the first build.
    static constexpr std::uint32_t kDropped = 0xffffffffU;
    void apply_selection(std::span<const std::uint32_t> new_index_of_old, std::size_t kept);
    /// Particles appended to the arrays since the last build (they enter no pair of the
    /// current list): their positions now as their build positions. No-op before the first
    /// build.
    void append_build_positions(std::span<const Eigen::Vector3d> x);
    /// The capacity the buffers of earlier builds kept released (after the arrays shrank: a
    /// decomposed rank's first rebuild from all N); the next build allocates what it needs.
    void release_spare();

    /// OpenMP threads of build() (≥ 1; the list is the same for every count).
    void set_threads(int threads) { m_threads = threads < 1 ? 1 : threads; }

    /// Number of builds so far.
    [[nodiscard]] std::uint64_t builds() const { return m_builds; }
    [[nodiscard]] double skin() const { return m_skin; }

    /// Cell edge (m) used by the last build (0 before the first build or with < 2 particles).
    [[nodiscard]] double last_cell_size() const { return m_last_cell_size; }
    /// Whether pairs() is currently sorted by (i, j) (false after apply_permutation until build).
    [[nodiscard]] bool pairs_sorted() const { return m_pairs_sorted; }

private:
    void build_pairs(std::span<const Eigen::Vector3d> x, std::span<const double> radius,
                     std::span<const std::uint8_t> region);
    void merge_previous(const std::vector<PairIJ>& previous, bool previous_sorted);

    double m_skin;
    std::uint64_t m_builds = 0;
    bool m_built = false;
    bool m_pairs_sorted = true;
    double m_last_cell_size = 0.0;
    std::vector<PairIJ> m_pairs;
    std::vector<std::int32_t> m_previous_index;
    std::vector<Eigen::Vector3d> m_x_at_build;
    // Scratch reused between builds (no allocation in steady state).
    std::vector<std::uint32_t> m_cell_start;
    std::vector<std::uint32_t> m_cell_items;
    std::vector<std::uint32_t> m_cell_of;
    std::vector<std::uint32_t> m_cell_counts; // per thread and cell: items, then first slot
    std::vector<std::array<double, 4>> m_cell_xr;
    std::vector<PairIJ> m_previous;
    std::vector<std::uint32_t> m_sorted_previous;
    int m_threads = 1;
    /// A thread's pairs during build(), on cache lines of its own: adjacent vectors shared a
    /// line, and each push_back of one thread (writing its end pointer) evicted the other's
    /// (false sharing; docs/PERFORMANCE.md has the cost).
    struct alignas(64) ThreadPairs {
        std::vector<PairIJ> pairs;
    };
    std::vector<ThreadPairs> m_thread_pairs;
    std::vector<std::size_t> m_part_offset; ///< where thread t's pairs start in m_pairs
};

/// The O(N²) oracle: same definition and order as NeighbourList::build().
[[nodiscard]] std::vector<PairIJ> brute_force_pairs(std::span<const Eigen::Vector3d> x,
                                                    std::span<const double> radius, double skin);

} // namespace drumbeat::sim
