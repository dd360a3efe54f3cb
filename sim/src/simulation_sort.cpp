// The spatial re-sort of Simulation: particles in Morton order, their contact histories with them.
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/spatial_order.hpp"
#include "drumbeat/sim/thread_range.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <omp.h>
#include <span>
#include <utility>
#include <vector>

namespace drumbeat::sim {

namespace {

/// out[k] = values[order[k]] for k in [begin, end); out already has values' size.
template <class T>
void gather_range(const std::vector<T>& values, std::span<const std::uint32_t> order,
                  std::vector<T>& out, std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
        out[k] = values[order[k]];
    }
}

} // namespace

// Morton order of the positions on a grid of half the smallest diameter (about half the
// neighbour cutoff, as LAMMPS sorts): neighbours in space become neighbours in memory. Every
// per-particle array moves with its particle; the neighbour list relabels its pairs in place so
// the contact histories stay aligned, and the next build() merges against it as usual.
void Simulation::sort_particles() {
    double r_min = std::numeric_limits<double>::infinity();
    for (const double r : m_radius) {
        r_min = std::min(r_min, r);
    }
    if (m_x.size() < 2 || !std::isfinite(r_min)) {
        return;
    }
    const auto order = spatial_order(m_x, r_min);
    const auto relabel = new_index_of_old(order);
    // Into scratch arrays kept between sorts (new ones cost a page fault per 4 kB: the wall
    // records alone are 0.8 kB per particle), each thread the range of its particles.
    const std::size_t n = m_x.size();
    SortScratch& s = m_sort_scratch;
    s.vec3.resize(5);
    s.real.resize(4);
    const std::array<std::vector<Vec3>*, 5> vec3 = {&m_x, &m_v, &m_w, &m_f, &m_t};
    const std::array<std::vector<double>*, 4> real = {&m_radius, &m_mass, &m_inv_mass,
                                                      &m_inv_inertia};
    for (auto& v : s.vec3) {
        v.resize(n);
    }
    for (auto& v : s.real) {
        v.resize(n);
    }
    s.species.resize(n);
    s.id.resize(n);
    s.walls.resize(n);
    s.wall_active.resize(n);
    const int threads = m_threads;
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
        const auto [k0, k1] = thread_range(n, threads > 1 ? omp_get_thread_num() : 0, threads);
        for (std::size_t a = 0; a < vec3.size(); ++a) {
            gather_range(*vec3[a], order, s.vec3[a], k0, k1);
        }
        for (std::size_t a = 0; a < real.size(); ++a) {
            gather_range(*real[a], order, s.real[a], k0, k1);
        }
        gather_range(m_species, order, s.species, k0, k1);
        gather_range(m_id, order, s.id, k0, k1);
        gather_range(m_wall_contacts, order, s.walls, k0, k1);
        gather_range(m_wall_active, order, s.wall_active, k0, k1);
    }
    for (std::size_t a = 0; a < vec3.size(); ++a) {
        vec3[a]->swap(s.vec3[a]);
    }
    for (std::size_t a = 0; a < real.size(); ++a) {
        real[a]->swap(s.real[a]);
    }
    m_species.swap(s.species);
    m_id.swap(s.id);
    m_wall_contacts.swap(s.walls);
    m_wall_active.swap(s.wall_active);
    // A pair whose new labels are in the other order (the list keeps i < j) swaps bodies 1 and
    // 2: the history's vectors defined from 1 to 2 change sign and the rolling torques swap.
    // (A pair history keeps no torque_2: it enters work_on_2, which counts for walls alone.)
    const auto pairs = m_neighbours.pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        TrackedContact* c = pair_record(k);
        if (c != nullptr && relabel[pairs[k].i] > relabel[pairs[k].j]) {
            ContactHistory& h = c->history;
            h.tangential = -h.tangential;
            h.normal = -h.normal;
            h.ft = -h.ft;
            std::swap(h.roll_1, h.roll_2);
        }
    }
    m_neighbours.apply_permutation(relabel);
    for (std::size_t t = 0; t < m_pair_reach.size(); ++t) {
        find_pair_reach(t); // the same pairs under new labels
    }
    ++m_sorts;
}

} // namespace drumbeat::sim
