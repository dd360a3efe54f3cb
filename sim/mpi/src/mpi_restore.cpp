// MpiDomain at a restore from a checkpoint (mpi_domain.hpp): each rank keeps the particles of
// its region of the first cut, so that no rank builds the whole state of the run.
//
// Every rank has read the whole checkpoint, so every rank knows every particle's z: each cuts
// the same slabs as the first rebuild cuts them (slab_boundaries at the count quantiles of z)
// and keeps the particles of its slab and of a halo of 2 r_max + 2 skin on either side (the
// list's halo and one skin more: the region of the first rebuild, which comes after at most one
// drift, stays inside it). Until that rebuild a rank owns its slab's particles (their z goes to
// every rank, their state to the ranks whose new region holds them, their wall records to
// their new owner) and holds the records of the pairs whose smaller id it owns; the first
// rebuild then runs as every later one (before_rebuild, hand_over).
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/slab_cut.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace drumbeat::sim {

std::vector<std::uint8_t> MpiDomain::restore_region(std::span<const double> z,
                                                    const ParticleCatalogue& catalogue,
                                                    double skin) {
    m_ghosts.clear_gathered(); // (the state of before the restore)
    if (m_restore_whole || m_size < 2) {
        return {};
    }
    if (m_divided) {
        throw InternalError("a restore of the ranks after their first rebuild");
    }
    const std::size_t n = z.size();
    if (n != catalogue.size()) {
        throw InternalError(fmt::format("a restore of the ranks with {} positions for {} particles",
                                        n, catalogue.size()));
    }
    for (std::size_t id = 0; id < n; ++id) {
        if (!std::isfinite(z[id])) {
            // (the guard stops the run at its first rebuild: every rank restores it all)
            return {};
        }
    }
    m_count = n;
    m_r_max = catalogue.max_radius();
    m_z.assign(z.begin(), z.end());
    const std::vector<double> bounds = slab_boundaries(m_z, {}, static_cast<std::size_t>(m_size));
    m_owner.assign(n, -1);
    for (std::size_t id = 0; id < n; ++id) {
        m_owner[id] = static_cast<int>(std::upper_bound(bounds.begin(), bounds.end(), m_z[id]) -
                                       bounds.begin());
    }
    const double halo = (2.0 * m_r_max + 2.0 * skin) * (1.0 + 1e-9);
    const double lo = m_rank > 0 ? bounds[static_cast<std::size_t>(m_rank - 1)] - halo : -HUGE_VAL;
    const double hi =
        m_rank + 1 < m_size ? bounds[static_cast<std::size_t>(m_rank)] + halo : HUGE_VAL;
    std::vector<std::uint8_t> keep(n, 0);
    for (std::size_t id = 0; id < n; ++id) {
        if (m_owner[id] == m_rank) {
            keep[id] = kRestoreOwned;
        } else if (m_z[id] >= lo && m_z[id] <= hi) {
            keep[id] = kRestoreHeld;
        }
    }
    m_restored = true;
    return keep;
}

void MpiDomain::restored(const DomainView& view) {
    if (!m_restored) {
        return;
    }
    const ParticleState& p = view.particles;
    m_owned.clear();
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (m_owner[p.id[i]] == m_rank) {
            m_owned.push_back(static_cast<std::uint32_t>(i));
        }
    }
    m_ghosts.set_owners(m_owner); // a gather before the first rebuild (a run of no step)
}

} // namespace drumbeat::sim
