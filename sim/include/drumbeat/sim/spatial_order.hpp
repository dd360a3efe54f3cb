#pragma once
/// @file spatial_order.hpp
/// Spatial sorting of particles for memory locality (docs/DESIGN.md §4 "Neighbours"; LAMMPS
/// `atom_modify sort`). Particles are ordered by the Morton (Z-order) key of their cell in a
/// uniform grid of the given cell size laid over their bounding box; ties keep the old order.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace drumbeat::sim {

/// order[k] = old index of the particle that goes to position k. cell_size (m) must be finite and
/// > 0 (InternalError otherwise); a grid finer than 2^21 cells per axis is coarsened to fit the
/// 63-bit key. Positions must be finite (InternalError otherwise). A typical choice is half the
/// neighbour cutoff, as LAMMPS does.
[[nodiscard]] std::vector<std::uint32_t> spatial_order(std::span<const Eigen::Vector3d> x,
                                                       double cell_size);

/// The inverse permutation: new_index_of_old[order[k]] = k (InternalError if `order` is not a
/// permutation of 0..n−1). This is what NeighbourList::apply_permutation() takes.
[[nodiscard]] std::vector<std::uint32_t> new_index_of_old(std::span<const std::uint32_t> order);

/// Gathers values into the new order: out[k] = values[order[k]].
template <class T>
[[nodiscard]] std::vector<T> gather_in_order(const std::vector<T>& values,
                                             std::span<const std::uint32_t> order) {
    std::vector<T> out;
    out.reserve(order.size());
    for (const std::uint32_t old : order) {
        out.push_back(values[old]);
    }
    return out;
}

} // namespace drumbeat::sim
