// Simulation's per-particle arrays under a domain whose ranks hold their own particles and
// their list region's alone (domain_hooks.hpp, docs/MPI.md "Arrays"): at a rebuild the
// particles entering a rank's region are appended before their owners' state arrives
// (append_particles, from before_rebuild), and after the new list took its histories the
// particles outside the region are dropped (compact_particles). Ids stay the run's; the
// catalogue gives any particle's static values.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/simulation.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <malloc.h>

namespace drumbeat::sim {

void Simulation::append_particles(std::span<const std::uint32_t> ids) {
    m_p.reserve_more(ids.size());
    m_contacts.walls.reserve_more(ids.size());
    for (const std::uint32_t id : ids) {
        if (id >= m_catalogue.size()) {
            throw InternalError(fmt::format("particle id {} appended to a run of {} particles", id,
                                            m_catalogue.size()));
        }
        const ParticleCatalogue::Body& b = m_catalogue.body(id);
        m_p.append(id, m_catalogue.species(id), b.radius, b.mass, b.inv_mass, b.inv_inertia);
        m_contacts.add_particle();
    }
    // (their build positions are never read: the rebuild that appends them builds the list)
    const std::vector<Vec3> origin(ids.size(), Vec3::Zero());
    m_neighbours.append_build_positions(origin);
}

// A selection in index order: the kept particles keep their relative order, so no pair of
// the list changes orientation and every sum over them runs in the same order as before.
bool Simulation::compact_particles(std::span<const std::uint8_t> keep) {
    const std::size_t n = m_p.size();
    if (keep.size() != n) {
        throw InternalError(
            fmt::format("a selection of {} particles for arrays of {}", keep.size(), n));
    }
    std::vector<std::uint32_t> order;
    order.reserve(n);
    std::vector<std::uint32_t> relabel(n, NeighbourList::kDropped);
    for (std::size_t i = 0; i < n; ++i) {
        if (keep[i] != 0) {
            relabel[i] = static_cast<std::uint32_t>(order.size());
            order.push_back(static_cast<std::uint32_t>(i));
        } else if (m_contacts.walls.active[i] != 0) {
            throw InternalError(fmt::format("particle {} is dropped from this rank's arrays "
                                            "with an open wall contact",
                                            m_p.id[i]));
        }
    }
    if (order.size() == n) {
        return false;
    }
    m_p.keep(order);
    m_contacts.walls.keep(order);
    m_neighbours.apply_selection(relabel, order.size());
    m_p.release_spare(); // (the arrays of all N after a start shrink to the region's)
    m_contacts.walls.release_spare();
    point_force_buffers();
    const bool shrunk = order.size() + order.size() / 8 < n;
    if (shrunk) { // the list's buffers of the builds over all N
        m_neighbours.release_spare();
    }
    return shrunk;
}

} // namespace drumbeat::sim
