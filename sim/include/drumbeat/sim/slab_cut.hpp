#pragma once
/// @file slab_cut.hpp
/// The faces of R axial slabs at the weighted quantiles of z (MpiDomain::list_region; no MPI
/// here, so it is tested in every build).
///
/// Given particle positions z_i along the drum axis (m) and weights w_i ≥ 0 (the work a particle
/// brings to its rank, dimensionless), slab_boundaries returns z_1 ≤ … ≤ z_{R−1}; slab r holds
/// the particles with z_r ≤ z < z_{r+1} (z_0 = −∞, z_R = +∞; slab_of). With W = Σ w_i and the
/// targets T_r = r W / R, each face is the lower weighted quantile
///     z_r = min { z_k : W(z ≤ z_k) > T_r },
/// so W(z < z_r) ≤ T_r < W(z ≤ z_r): the slabs below face r hold at most the share r/R of the
/// weight and the particle (or the group of equal z) at the face would take them past it. In
/// the sorted order this is the particle at the largest position k with R · S_k ≤ r · W, where
/// S_k is the weight of the k particles before it (the comparison is made without a division).
/// With unit weights S_k = k, W = N and k = min(N − 1, ⌊r N / R⌋): the particle-count quantiles
/// (the cut of a count balance, bit for bit). Particles of equal z are never split (each lies
/// on one side of every face); a zero weight never moves a face past a particle of positive
/// weight; with R > N some slabs are empty (equal faces); with N = 0 every face is 0; with
/// W = 0 the cut is the count one.
///
/// Deterministic: the sort is by (z, index), the sums are made in that order, so the same
/// inputs give the same faces, bit for bit, on every rank.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace drumbeat::sim {

/// The R − 1 faces (ascending). `weight`: one per particle, finite and ≥ 0, or empty (unit
/// weights). Throws std::invalid_argument on slabs == 0, a weight count other than z's, a
/// negative or non-finite weight, or a non-finite z.
[[nodiscard]] std::vector<double>
slab_boundaries(std::span<const double> z, std::span<const double> weight, std::size_t slabs);

/// The largest slab's weight over the mean slab's, W_max / (W / R), for the faces `boundaries`
/// (R − 1 of them; the particles' slabs by slab_of): 1 for an even cut, 1 with no weight at
/// all. `weight` empty: unit weights (the counts). The sums are made in index order (the same
/// inputs give the same bits). MpiDomain keeps the last rebuild's faces while this stays
/// within 1 + `decomposition.tolerance` (no sort, and no particle changes owner for a face's
/// drift), and cuts anew with slab_boundaries past it.
[[nodiscard]] double slab_imbalance(std::span<const double> z, std::span<const double> weight,
                                    std::span<const double> boundaries);

/// The slab of a particle at `z`: the number of faces ≤ z.
[[nodiscard]] std::size_t slab_of(std::span<const double> boundaries, double z) noexcept;

/// The work weight of a particle for a work-balanced cut (MpiDomain, scene key
/// `decomposition.balance` = "work"):
///     w = 1 + c_cand · n_cand + c_touch · n_touch + c_wall · n_wall,
/// where n_cand is the number of candidate pairs of the last neighbour list that the particle
/// evaluates (it is the pair's particle of smaller id), n_touch those of them with an open
/// contact at the rebuild, n_wall its open wall contacts (0 … 3), and 1 stands for the
/// per-particle work of a step (the half kicks and drift, the wall gates). The c are a
/// candidate's, a touching pair's and an open wall contact's time in units of a particle's,
/// measured (docs/PERFORMANCE.md "Work-balanced slabs"). Counts, not times: the weight, and so
/// the cut, is the same in a repeated run (docs/DECISIONS.md item 9).
struct WorkWeight {
    static constexpr double kCandidate = 0.25;
    static constexpr double kTouching = 1.5;
    static constexpr double kWall = 3.0;
    [[nodiscard]] static constexpr double of(std::uint32_t candidates, std::uint32_t touching,
                                             int walls) noexcept {
        return 1.0 + kCandidate * static_cast<double>(candidates) +
               kTouching * static_cast<double>(touching) + kWall * static_cast<double>(walls);
    }
};

} // namespace drumbeat::sim
