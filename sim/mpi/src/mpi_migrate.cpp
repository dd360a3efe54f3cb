// MpiDomain at a neighbour rebuild, before the re-sort (mpi_domain.hpp): the new slabs from
// every particle's z, and each rank's list region brought up to date by the particles' owners.
// (A rebuild that keeps the last faces gathers no z: mpi_faces_kept.cpp; before_rebuild
// chooses.)
//
// 1. Each rank sends the z of the particles it owns, in id order, to every rank
//    (MPI_Allgatherv, 8 B a particle): every rank knows the owners by id (those of the last
//    rebuild), so it has every particle's z by id without an id on the wire.
// 2. Every rank cuts the same slabs from the same values (slab_boundaries; with the work
//    balance, from the owners' work weights, gathered in id order as the z) and finds the same new
//    owners and the same list regions (slab and halo) of every rank.
// 3. The particles of its new region that a rank's arrays lack are appended (take_region).
// 4. Each owner sends each other rank x, v and ω of its particles inside that rank's region,
//    in id order (72 B a particle; the receiver knows which from step 1): a particle that
//    changes owner lies in its new owner's slab, so its new owner gets its state this way;
//    its wall records follow (move_wall_records), and a rank releases those of the particles
//    it no longer owns.
// Afterwards a rank's copies of the particles of its region are current; those outside it are
// left as they were (stale) until the list, which leaves them out (list_region), has taken its
// histories: then they are dropped (kept_particles), so they enter no pair, no ghost list and
// no sum.
//
// A particle that the stability guard would stop at (a non-finite state, or outside the drum)
// is sent as a NaN z: every rank then sees it and the guard's test of the ranks
// (check_stability, mpi_guard.cpp) stops every rank alike, naming it from its owner's state.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/slab_cut.hpp"
#include "vec3_pack.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <optional>

namespace drumbeat::sim {

namespace {
constexpr int kTag = 0x6d67;                   // the region messages of a rebuild
constexpr std::size_t kState = kParticleState; // x, v, ω
} // namespace

void MpiDomain::before_rebuild(const DomainView& view) {
    std::optional<PhaseTimer> timer(std::in_place, times(), DomainPhase::gather);
    m_rebuild_mark = m_stats.bytes_sent + m_ghosts.bytes_sent();
    ParticleState& p = view.particles;
    if (view.catalogue == nullptr) {
        throw InternalError("a rebuild of the ranks without the particles' catalogue");
    }
    const std::size_t n = view.catalogue->size(); // the run's particles
    m_count = n;
    index_by_id(p);
    // The first build of a start (or of a restore that kept every particle): every rank holds
    // it all. After a restore that kept each rank's region (mpi_restore.cpp) the restore's cut
    // names the owners, as a rebuild's would.
    const bool whole = !m_divided && !m_restored;
    if (whole && p.size() != n) {
        throw InternalError(fmt::format("the first rebuild of the ranks with {} of {} particles "
                                        "held",
                                        p.size(), n));
    }
    if (m_r_max < 0.0) { // radii never change
        m_r_max = view.catalogue->max_radius();
    }
    // With the work balance and a tolerance, the last faces are tested first, from each rank's
    // own particles; while they hold no z travels (mpi_faces_kept.cpp).
    const bool may_keep = m_divided && m_balance == schema::SlabBalance::work &&
                          m_tolerance > 0.0 &&
                          m_bounds.size() + 1 == static_cast<std::size_t>(m_size);
    bool kept = false;
    if (may_keep) {
        double failing = own_z(view);
        // (m_index is the last rebuild's, as its list) The weights travel only for a new cut.
        const std::vector<double> own = own_work_weights(view);
        kept = faces_hold(own, failing);
        if (failing > 0.0) {
            check_stability(view, 0.0); // throws on every rank: an owner's particle fails
            throw InternalError("a rank counted a failing particle that no guard test fails");
        }
        if (!kept) {
            gather_z(view); // (every z finite: tested above)
            gather_work_weights(own);
        }
    } else if (!whole) {
        if (!gather_z(view)) {
            check_stability(view, 0.0); // throws on every rank: an owner's particle fails
            throw InternalError("a rank sent a failing particle's z that no guard test fails");
        }
        if (m_divided && m_balance == schema::SlabBalance::work) {
            gather_work_weights(own_work_weights(view));
        }
    }
    if (whole) {
        m_z.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            m_z[p.id[i]] = p.x[i].z();
        }
    }
    if (kept && !m_gather_kept) {
        keep_faces(view);
    } else {
        if (kept) { // a test's: the faces kept from every z gathered, for comparison
            gather_z(view);
        }
        cut_slabs(view, !kept);
        take_region(view);
        if (!whole) {
            send_regions(view);
        }
    }
    if (m_old_owner.size() == n && m_move_records) {
        timer.emplace(times(), DomainPhase::wall_records);
        move_wall_records(view);
    }
    // A rank holds the wall records of its own particles alone (those it handed over were
    // sent above, or are kept by their owner).
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (view.contacts.walls.active[i] != 0 && m_owner[p.id[i]] != m_rank) {
            view.contacts.walls.clear(i);
        }
    }
}

// The particles of this rank's new region that its arrays lack, appended in id order (their
// state comes from their owners next).
void MpiDomain::take_region(const DomainView& view) {
    const auto me = static_cast<std::size_t>(m_rank);
    std::vector<std::uint32_t> lacking;
    for (std::size_t id = 0; id < m_z.size(); ++id) {
        if (m_index[id] == kNotHeld && in_region(m_z[id], me)) {
            lacking.push_back(static_cast<std::uint32_t>(id));
        }
    }
    if (lacking.empty()) {
        return;
    }
    if (!view.append) {
        throw InternalError("a rank lacks particles of its region and cannot append them");
    }
    const std::size_t first = view.particles.size();
    view.append(lacking);
    for (std::size_t k = 0; k < lacking.size(); ++k) {
        m_index[lacking[k]] = static_cast<std::uint32_t>(first + k);
    }
    m_stats.appended_particles += lacking.size();
}

std::span<const std::uint8_t> MpiDomain::kept_particles() {
    if (!m_compact) {
        return {};
    }
    return m_region; // (list_region's of this rebuild, by the indices of the list)
}

double MpiDomain::tested_z(const DomainView& view, std::size_t i) noexcept {
    const ParticleState& p = view.particles;
    const bool fine = p.x[i].allFinite() && p.v[i].allFinite() && p.w[i].allFinite() &&
                      (view.walls == nullptr || view.walls->contains(p.x[i]));
    return fine ? p.x[i].z() : NAN;
}

bool MpiDomain::gather_z(const DomainView& view) {
    const std::size_t n = m_owner.size();
    const auto ranks = static_cast<std::size_t>(m_size);
    std::vector<int> counts(ranks, 0);
    std::vector<int> displs(ranks, 0);
    m_z_mine.clear();
    for (std::size_t id = 0; id < n; ++id) {
        const int o = m_owner[id];
        ++counts[static_cast<std::size_t>(o)];
        if (o == m_rank) {
            m_z_mine.push_back(tested_z(view, m_index[id]));
        }
    }
    for (std::size_t r = 1; r < ranks; ++r) {
        displs[r] = displs[r - 1] + counts[r - 1];
    }
    m_z_all.resize(n);
    MPI_Allgatherv(m_z_mine.data(), static_cast<int>(m_z_mine.size()), MPI_DOUBLE, m_z_all.data(),
                   counts.data(), displs.data(), MPI_DOUBLE, m_comm);
    m_stats.bytes_sent += 8ULL * m_z_mine.size() * static_cast<std::uint64_t>(m_size - 1);
    m_z.resize(n);
    bool fine = true;
    for (std::size_t id = 0; id < n; ++id) {
        const auto o = static_cast<std::size_t>(m_owner[id]);
        m_z[id] = m_z_all[static_cast<std::size_t>(displs[o]++)];
        fine = fine && std::isfinite(m_z[id]);
    }
    return fine;
}

// The slabs (owners by id: the re-sort does not move them) and every rank's list region: its
// slab and a halo of the largest pair cutoff, 2 r_max + skin, on each side. The list then holds
// every pair this rank evaluates and every pair of another rank that reaches one of its
// particles (the pairs its ghost lists come from). The halo is widened by 1e-9 of itself
// against the round-off of |z_i − z_j| against the cutoff.
void MpiDomain::cut_slabs(const DomainView& view, bool new_faces) {
    const std::size_t n = m_z.size();
    // At the count quantiles, or the work weights' (slab_cut.hpp; by id, every rank the same
    // values: the same faces).
    if (new_faces) {
        const std::span<const double> weight =
            m_weighted ? std::span<const double>(m_weight) : std::span<const double>();
        m_bounds = slab_boundaries(m_z, weight, static_cast<std::size_t>(m_size));
        ++m_stats.cuts;
    }
    m_weighted = false;
    m_old_owner.swap(m_owner); // by id: the last rebuild's
    m_owner.assign(n, -1);
    for (std::size_t id = 0; id < n; ++id) {
        m_owner[id] = static_cast<int>(std::upper_bound(m_bounds.begin(), m_bounds.end(), m_z[id]) -
                                       m_bounds.begin());
    }
    if (m_old_owner.size() == n && m_divided) { // (not the restore's cut)
        for (std::size_t id = 0; id < n; ++id) {
            // (each rank counts those it takes over: the sum over the ranks is the run's)
            m_stats.migrations += m_old_owner[id] != m_owner[id] && m_owner[id] == m_rank ? 1 : 0;
        }
    }
    set_regions(view);
}

void MpiDomain::set_regions(const DomainView& view) {
    const double halo = (2.0 * m_r_max + view.neighbours.skin()) * (1.0 + 1e-9);
    m_lo.assign(static_cast<std::size_t>(m_size), -HUGE_VAL);
    m_hi.assign(static_cast<std::size_t>(m_size), HUGE_VAL);
    for (std::size_t r = 0; r + 1 < static_cast<std::size_t>(m_size); ++r) {
        m_hi[r] = m_bounds[r] + halo;
        m_lo[r + 1] = m_bounds[r] - halo;
    }
}

void MpiDomain::send_regions(const DomainView& view) {
    ParticleState& p = view.particles;
    const std::size_t n = m_z.size();
    const auto ranks = static_cast<std::size_t>(m_size);
    const auto me = static_cast<std::size_t>(m_rank);
    m_out.resize(ranks);
    m_in.resize(ranks);
    std::vector<std::size_t> expect(ranks, 0);
    for (auto& o : m_out) {
        o.clear();
    }
    for (std::size_t id = 0; id < n; ++id) {
        const auto o = static_cast<std::size_t>(m_old_owner[id]);
        const double z = m_z[id];
        if (o != me) {
            expect[o] += in_region(z, me) ? 1 : 0;
            continue;
        }
        const std::uint32_t i = m_index[id];
        for (std::size_t s = 0; s < ranks; ++s) {
            if (s != me && in_region(z, s)) {
                std::vector<double>& out = m_out[s];
                out.resize(out.size() + kState);
                put_state(out.data() + out.size() - kState, p, i);
            }
        }
    }
    std::vector<MPI_Request> requests;
    for (std::size_t s = 0; s < ranks; ++s) {
        if (s != me && expect[s] > 0) {
            m_in[s].resize(kState * expect[s]);
            requests.emplace_back();
            MPI_Irecv(m_in[s].data(), static_cast<int>(m_in[s].size()), MPI_DOUBLE,
                      static_cast<int>(s), kTag, m_comm, &requests.back());
        }
    }
    for (std::size_t s = 0; s < ranks; ++s) {
        if (s != me && !m_out[s].empty()) {
            requests.emplace_back();
            MPI_Isend(m_out[s].data(), static_cast<int>(m_out[s].size()), MPI_DOUBLE,
                      static_cast<int>(s), kTag, m_comm, &requests.back());
            m_stats.bytes_sent += 8ULL * m_out[s].size();
        }
    }
    MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    std::vector<std::size_t> at(ranks, 0);
    for (std::size_t id = 0; id < n; ++id) {
        const auto o = static_cast<std::size_t>(m_old_owner[id]);
        if (o == me || !in_region(m_z[id], me)) {
            continue;
        }
        const double* in = m_in[o].data() + at[o];
        at[o] += kState;
        if (m_drop_migrants && m_owner[id] == m_rank) {
            continue; // a test's lost state: the new owner keeps its stale copy
        }
        get_state(in, p, m_index[id]);
    }
}

// After the re-sort: the particles of this rank's region, by index. Their z is the one
// gathered (their copies are current); a particle outside it may be stale and is left out.
std::span<const std::uint8_t> MpiDomain::list_region(const DomainView& view) {
    const PhaseTimer timer(times(), DomainPhase::slab_cut);
    const ParticleState& p = view.particles;
    m_region.assign(p.size(), 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        m_region[i] = in_region(m_z[p.id[i]], static_cast<std::size_t>(m_rank)) ? 1 : 0;
    }
    return m_region;
}

// Before the re-sort, with this rebuild's owners and regions (before_rebuild).
std::span<const std::uint8_t> MpiDomain::sort_groups(const DomainView& view) {
    const ParticleState& p = view.particles;
    const auto me = static_cast<std::size_t>(m_rank);
    if (m_owner.empty() || m_z.size() != m_owner.size()) {
        return {}; // before the first cut: the plain order
    }
    m_group.assign(p.size(), kStaleGroup);
    for (std::size_t i = 0; i < p.size(); ++i) {
        const std::uint32_t id = p.id[i];
        m_group[i] = m_owner[id] == m_rank ? 0 : in_region(m_z[id], me) ? 1 : kStaleGroup;
    }
    return m_group;
}

} // namespace drumbeat::sim
