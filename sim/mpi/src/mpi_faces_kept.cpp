// MpiDomain at a neighbour rebuild that keeps the last faces (mpi_domain.hpp): no rank learns
// every particle's z.
//
// With the work balance and a tolerance (decomposition.tolerance > 0), each rank first tests the
// last faces from its own particles (faces_hold: each rank's sums of its particles' weights by
// slab, added in rank order). They hold at nearly every rebuild, and then the new owner of a
// particle depends on its own z alone (slab_of the faces), which its last owner holds:
// 1. each rank finds the new owner of each particle it owns; the particles that change owner go
//    to every rank as (id, new owner) (MPI_Allgatherv, 8 B each: they are few), so that every
//    rank keeps every owner by id as the full gather would make it;
// 2. each rank sends each other rank the id, x, v and ω of its particles inside that rank's
//    list region (MPI_Alltoall of the counts, then MPI_Alltoallv; 80 B a particle): the
//    receiver learns which particles its region holds from what comes, appends those its arrays
//    lack (in id order, as take_region) and brings the others up to date;
// 3. the particles a rank holds that neither it owned nor any rank sent lie outside its region:
//    their z is marked NaN (never in a region), so they are stale and dropped after the list, as
//    after a full gather.
// The owners, the regions, the appended order and the states are those the gather of every z
// gives (mpi_migrate.cpp): the same run, bit for bit. A rebuild that cuts new faces (the faces'
// test fails, a count balance, no tolerance, the first rebuild of a run or of a restore) gathers
// every z as before.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/slab_cut.hpp"
#include "mpi_gather.hpp"
#include "vec3_pack.hpp"

#include <algorithm>
#include <cmath>

namespace drumbeat::sim {

namespace {
constexpr std::size_t kSent = 1 + kParticleState; // id, x, v, ω
} // namespace

double MpiDomain::own_z(const DomainView& view) {
    const ParticleState& p = view.particles;
    m_z.resize(m_owner.size());
    double failing = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const std::uint32_t id = p.id[i];
        if (m_owner[id] != m_rank) {
            continue;
        }
        m_z[id] = tested_z(view, i);
        failing += std::isnan(m_z[id]) ? 1.0 : 0.0;
    }
    return failing;
}

void MpiDomain::keep_faces(const DomainView& view) {
    ParticleState& p = view.particles;
    const auto ranks = static_cast<std::size_t>(m_size);
    const auto me = static_cast<std::size_t>(m_rank);
    ++m_stats.kept_faces;
    // The buffers of a new cut (every z, every weight: 16 B a particle of the run on every rank)
    // are released while the faces stay; a run that cuts at every rebuild keeps them.
    std::vector<double>().swap(m_z_all);
    std::vector<double>().swap(m_z_mine);
    std::vector<double>().swap(m_weight);
    // 1. The new owners (the faces are the last rebuild's).
    // The ids this rank owned, in its index order: no order is needed (each message names its
    // particles, the receiver appends in id order and places by id).
    std::vector<std::uint32_t> mine;
    mine.reserve(m_owned.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (m_owner[p.id[i]] == m_rank) {
            mine.push_back(p.id[i]);
        }
    }
    std::vector<std::uint32_t> leaving; // id, new owner
    for (const std::uint32_t id : mine) {
        const auto s = static_cast<std::uint32_t>(slab_of(m_bounds, m_z[id]));
        if (s != me) {
            leaving.push_back(id);
            leaving.push_back(s);
        }
    }
    std::vector<int> counts;
    const std::vector<std::uint32_t> moved =
        all_gather(m_comm, leaving, counts, m_stats.bytes_sent);
    m_old_owner = m_owner;
    for (std::size_t k = 0; k + 1 < moved.size(); k += 2) {
        m_owner[moved[k]] = static_cast<int>(moved[k + 1]);
        m_stats.migrations += moved[k + 1] == me ? 1 : 0;
    }
    set_regions(view);
    // 2. The states of the regions, named by id.
    std::vector<std::vector<double>> out(ranks);
    for (const std::uint32_t id : mine) {
        const double z = m_z[id];
        const std::uint32_t i = m_index[id];
        for (std::size_t s = 0; s < ranks; ++s) {
            if (s != me && in_region(z, s)) {
                std::vector<double>& o = out[s];
                o.resize(o.size() + kSent);
                double* at = o.data() + o.size() - kSent;
                at[0] = static_cast<double>(id);
                put_state(at + 1, p, i);
            }
        }
    }
    const std::vector<double> in = all_to_all(m_comm, out, m_stats.bytes_sent);
    // 3. Which of the held particles are current: this rank's own and those sent.
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (m_old_owner[p.id[i]] != m_rank) {
            m_z[p.id[i]] = NAN;
        }
    }
    std::vector<std::uint32_t> lacking;
    for (std::size_t at = 0; at < in.size(); at += kSent) {
        const auto id = static_cast<std::uint32_t>(in[at]);
        if (id >= m_owner.size() || m_old_owner[id] == m_rank) {
            throw InternalError("a rebuild that kept its faces: a region state of a particle "
                                "that is not the sender's");
        }
        m_z[id] = in[at + 3]; // (x's z: the bits its owner tested)
        if (m_index[id] == kNotHeld) {
            lacking.push_back(id);
        }
    }
    std::sort(lacking.begin(), lacking.end());
    if (!lacking.empty()) {
        if (!view.append) {
            throw InternalError("a rank lacks particles of its region and cannot append them");
        }
        const std::size_t first = p.size();
        view.append(lacking);
        for (std::size_t k = 0; k < lacking.size(); ++k) {
            m_index[lacking[k]] = static_cast<std::uint32_t>(first + k);
        }
        m_stats.appended_particles += lacking.size();
    }
    for (std::size_t at = 0; at < in.size(); at += kSent) {
        const auto id = static_cast<std::uint32_t>(in[at]);
        if (m_drop_migrants && m_owner[id] == m_rank) {
            continue; // a test's lost state: the new owner keeps its stale copy
        }
        get_state(in.data() + at + 1, p, m_index[id]);
    }
}

} // namespace drumbeat::sim
