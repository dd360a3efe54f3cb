#pragma once
/// @file particle_state.hpp
/// ParticleState: the per-particle arrays of the engine (structure of arrays, double precision),
/// declared once: position x (m), velocity v (m/s), angular velocity w (rad/s), force f (N) and
/// torque t (N·m) of the current force sample, radius (m), mass (kg), 1/m, 1/I with
/// I = (2/5) m r² (a solid sphere), species index and id (the order of add()).
///
/// Index order is not id order once the particles have been re-sorted (permute()); frames, the
/// run meta, events and messages use ids. Everything the engine keeps per particle elsewhere
/// (the wall contacts of ContactStore) is permuted with the same order.
#include "drumbeat/sim/vec3.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace drumbeat::sim {

struct ParticleState {
    std::vector<Vec3> x, v, w, f, t;
    std::vector<double> radius, mass, inv_mass, inv_inertia;
    std::vector<std::uint8_t> species;
    std::vector<std::uint32_t> id;

    [[nodiscard]] std::size_t size() const noexcept { return x.size(); }
    /// Appends a sphere of radius r (m) and mass m (kg), force and torque zero; its id is its
    /// index. Returns the index.
    std::uint32_t add(std::uint8_t species_index, double r, double m, const Vec3& position,
                      const Vec3& velocity, const Vec3& omega);
    /// The smallest radius (m); +∞ when empty.
    [[nodiscard]] double min_radius() const noexcept;
    /// Appends particle `id` with the given static values, at rest at the origin, force and
    /// torque zero (a decomposed rank's copy of a particle entering its region, whose state
    /// its owner sends next). Returns the index.
    std::uint32_t append(std::uint32_t particle_id, std::uint8_t species_index, double r, double m,
                         double inverse_mass, double inverse_inertia);
    /// Moves particle order[k] to index k, for every array, on `threads` threads (order is a
    /// permutation of [0, size())). The arrays are gathered into scratch kept between calls
    /// (fresh ones cost a page fault per 4 kB) and swapped in.
    void permute(std::span<const std::uint32_t> order, int threads);
    /// Keeps the particles `order` lists (ascending indices), in place: particle order[k] at
    /// index k, the arrays cut to order.size().
    void keep(std::span<const std::uint32_t> order);
    /// Room for `more` appended particles in every array (vector_capacity.hpp reserve_more).
    void reserve_more(std::size_t more);
    /// Every array's and the scratch's capacity brought near the length after keep()
    /// (vector_capacity.hpp).
    void release_spare();

private:
    /// f(array) for each of the arrays above.
    template <class F>
    void for_each_array(F visit);
    struct Scratch {
        std::vector<Vec3> vec3[5];
        std::vector<double> real[4];
        std::vector<std::uint8_t> species;
        std::vector<std::uint32_t> id;
    };
    Scratch m_scratch;
};

/// out[k] = values[order[k]] for k in [begin, end); out already has values' size.
template <class T>
void gather_range(const std::vector<T>& values, std::span<const std::uint32_t> order,
                  std::vector<T>& out, std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
        out[k] = values[order[k]];
    }
}

} // namespace drumbeat::sim
