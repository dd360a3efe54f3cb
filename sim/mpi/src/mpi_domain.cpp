#include "drumbeat/sim/mpi_domain.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/slab_cut.hpp"
#include "drumbeat/sim/stability_error.hpp"
#include "mpi_gather.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <optional>
#include <string>

namespace drumbeat::sim {

MpiDomain::MpiDomain(MPI_Comm comm, const std::atomic<bool>* local_stop)
    : m_comm(comm), m_local_stop(local_stop), m_ghosts(comm) {
    MPI_Comm_rank(comm, &m_rank);
    MPI_Comm_size(comm, &m_size);
}

// The masks of the new list (a pair goes with its particle of smaller id), the ghost lists,
// the wall records of the particles that changed owner (and a rank's records of the particles
// it does not own released).
void MpiDomain::after_rebuild(const DomainView& view) {
    const PhaseTimer timer(times(), DomainPhase::slab_cut);
    ParticleState& p = view.particles;
    const std::size_t n = p.size(); // held: its own and its region's (kept_particles)
    m_particle_mask.assign(n, 0);
    m_owned.clear();
    for (std::size_t i = 0; i < n; ++i) {
        m_particle_mask[i] = m_owner[p.id[i]] == m_rank ? 1 : 0;
        if (m_particle_mask[i] != 0) {
            m_owned.push_back(static_cast<std::uint32_t>(i));
        }
    }
    m_stats.owned_particles += m_owned.size();
    m_stats.held_particles += n;
    const auto pairs = view.neighbours.pairs();
    // One entry more than pairs: not empty (so not null) when the list has none (a sparse bed).
    m_pair_mask.assign(pairs.size() + 1, 0);
    m_divided = true;
    m_restored = false;
    m_pairs.clear();
    std::vector<int> owner(n);
    for (std::size_t i = 0; i < n; ++i) {
        owner[i] = m_owner[p.id[i]];
    }
    std::vector<int> evaluator(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        const auto [i, j] = pairs[k];
        const int o = p.id[i] < p.id[j] ? owner[i] : owner[j];
        evaluator[k] = o;
        m_stats.straddling_pairs += (owner[i] != owner[j] && o == m_rank) ? 1 : 0;
        if (o == m_rank) {
            m_pair_mask[k] = 1;
            m_pairs.push_back(static_cast<std::uint32_t>(k));
        }
    }
    m_stats.rebuild_bytes += m_stats.bytes_sent + m_ghosts.bytes_sent() - m_rebuild_mark;
    m_ghosts.build(m_owner, owner, p.id, pairs, evaluator);
    m_inner.clear();
    std::set_difference(m_owned.begin(), m_owned.end(), m_ghosts.sent().begin(),
                        m_ghosts.sent().end(), std::back_inserter(m_inner));
    count_work(view);
    m_stats.ghost_particles += m_ghosts.ghosts();
    ++m_stats.rebuilds;
    // The step's forces restart: gravity on the owned particles (as Integrator::kick_drift
    // leaves them), zero on the others (their owner holds gravity; a ghost's sum goes back).
    const Vec3 zero = Vec3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        p.f[i] = m_particle_mask[i] != 0 ? p.mass[i] * view.gravity : zero;
        p.t[i] = zero;
    }
    // A test's: the copies no step reads until the next rebuild (neither owned nor ghosts: stale
    // from now on) unreadable (x finite: the list's build checks every position).
    if (m_poison_stale) {
        const Vec3 far = Vec3::Constant(1e3);
        const Vec3 nan = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
        std::vector<std::uint8_t> read(m_particle_mask);
        m_ghosts.mark_ghosts(read);
        for (std::size_t i = 0; i < n; ++i) {
            if (read[i] == 0) {
                p.x[i] = far;
                p.v[i] = p.w[i] = nan;
            }
        }
    }
}

void MpiDomain::forces_reset(const DomainView& view) {
    if (m_particle_mask.empty()) {
        return;
    }
    ParticleState& p = view.particles;
    const Vec3 zero = Vec3::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (m_particle_mask[i] == 0) {
            p.f[i] = zero;
        }
    }
}

// The stale test is known from the last agree at every step but the first after a restore;
// there its reduction overlaps the ghosts' exchange, which is made at every step (at a stale
// step the gather of the rebuild brings the same values again).
bool MpiDomain::after_drift(const DomainView& view, bool stale, bool agreed) {
    const PhaseTimer timer(times(), DomainPhase::ghost_forward);
    int mine = stale ? 1 : 0;
    int any = mine;
    MPI_Request request = MPI_REQUEST_NULL;
    if (!agreed) {
        MPI_Iallreduce(&mine, &any, 1, MPI_INT, MPI_MAX, m_comm, &request);
        m_stats.bytes_sent += 4ULL * static_cast<std::uint64_t>(m_size - 1);
    }
    if (m_ghosts_posted) {
        m_ghosts.finish_forward(view.particles, request);
    } else if (!m_particle_mask.empty()) {
        m_ghosts.forward(view.particles, request);
    } else {
        MPI_Wait(&request, MPI_STATUS_IGNORE);
    }
    m_ghosts_posted = false;
    return any != 0;
}

// (timed as part of the drift, and of the wall loop: the calls come inside those phases)
void MpiDomain::post_ghosts(const DomainView& view) {
    if (!m_particle_mask.empty()) {
        m_ghosts.post_forward(view.particles);
        m_ghosts_posted = true;
    }
}

void MpiDomain::post_ghost_forces(const DomainView& view) {
    if (!m_particle_mask.empty()) {
        m_ghosts.post_reverse(view.particles);
        m_forces_posted = true;
    }
}

void MpiDomain::exchange_forces(const DomainView& view) {
    ++m_stats.exchanges;
    m_stats.particle_samples += m_work.particles;
    m_stats.candidate_samples += m_work.candidates;
    m_stats.touching_samples += m_work.touching;
    m_stats.wall_samples += m_work.walls;
    const PhaseTimer timer(times(), DomainPhase::ghost_reverse);
    if (m_forces_posted) { // (the force region posts them whenever this rank has ghost lists)
        m_ghosts.finish_reverse(view.particles);
    }
    m_forces_posted = false;
}

// (before the first rebuild every rank holds every particle: the buffer is its own, no message)
void MpiDomain::gather(const DomainView& view, bool everywhere) {
    const PhaseTimer timer(times(), DomainPhase::gather);
    m_ghosts.gather(view.particles, everywhere);
}

bool MpiDomain::collect(RankShare& share) {
    std::uint64_t& sent = m_stats.bytes_sent;
    if (m_drop_collected == m_rank) {
        share.pairs.clear();
        share.pair_records.clear();
    }
    share.pairs = gather_to_root(m_comm, share.pairs, &sent);
    share.pair_records = gather_to_root(m_comm, share.pair_records, &sent);
    share.particles = gather_to_root(m_comm, share.particles, &sent);
    share.walls = gather_to_root(m_comm, share.walls, &sent);
    share.wall_active = gather_to_root(m_comm, share.wall_active, &sent);
    share.force = gather_to_root(m_comm, share.force, &sent);
    share.torque = gather_to_root(m_comm, share.torque, &sent);
    share.build_position = gather_to_root(m_comm, share.build_position, &sent);
    const std::size_t k = share.sums.size();
    const auto sums = gather_to_root(m_comm, share.sums, &sent);
    if (m_rank != 0) {
        return false;
    }
    // Added in rank order (the same bits whatever MPI's reduction order).
    std::fill(share.sums.begin(), share.sums.end(), 0.0);
    for (std::size_t r = 0; r < static_cast<std::size_t>(m_size); ++r) {
        for (std::size_t c = 0; c < k; ++c) {
            share.sums[c] += sums[r * k + c];
        }
    }
    return true;
}

MpiDomainStats MpiDomain::stats() const noexcept {
    MpiDomainStats s = m_stats;
    s.bytes_sent += m_ghosts.bytes_sent();
    return s;
}

// Every rank's {kinetic, outside, failure, stop, next_stale}, added in rank order on every rank
// (the same bits everywhere, whatever MPI's reduction order).
void MpiDomain::agree(const DomainView& view, bool& outside, double& kinetic, bool& next_stale) {
    const PhaseTimer timer(times(), DomainPhase::agree);
    std::exception_ptr failure;
    for (const ForceAccount& a : view.accounts) {
        if (a.failure && !failure) {
            failure = a.failure;
        }
    }
    constexpr std::size_t kValues = 5;
    const double mine[kValues] = {kinetic, outside ? 1.0 : 0.0, failure ? 1.0 : 0.0,
                                  m_local_stop != nullptr && m_local_stop->load() ? 1.0 : 0.0,
                                  next_stale ? 1.0 : 0.0};
    m_agreed.resize(kValues * static_cast<std::size_t>(m_size));
    MPI_Allgather(mine, kValues, MPI_DOUBLE, m_agreed.data(), kValues, MPI_DOUBLE, m_comm);
    m_stats.bytes_sent += 8ULL * kValues * static_cast<std::uint64_t>(m_size - 1);
    double sum[kValues] = {0, 0, 0, 0, 0};
    for (std::size_t r = 0; r < static_cast<std::size_t>(m_size); ++r) {
        for (std::size_t c = 0; c < kValues; ++c) {
            sum[c] += m_agreed[kValues * r + c];
        }
    }
    kinetic = sum[0];
    outside = sum[1] > 0.0;
    next_stale = sum[4] > 0.0;
    if (sum[3] > 0.0) {
        m_stop_all.store(true);
    }
    if (sum[2] > 0.0) {
        rethrow_failure(view, failure);
    }
}

void MpiDomain::rethrow_failure(const DomainView& view, std::exception_ptr failure) {
    int first = failure ? m_rank : m_size;
    MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, m_comm);
    std::string message;
    double fields[4] = {static_cast<double>(StabilityFailure::overlap), view.clock.time,
                        static_cast<double>(view.clock.steps), -1.0};
    if (m_rank == first) {
        try {
            std::rethrow_exception(failure);
        } catch (const StabilityError& e) {
            message = e.what();
            fields[0] = static_cast<double>(e.failure());
            fields[1] = e.time();
            fields[2] = static_cast<double>(e.step());
            fields[3] = static_cast<double>(e.particle_id());
        } catch (const std::exception& e) {
            message = e.what();
            fields[0] = -1.0;
        }
    }
    int length = static_cast<int>(message.size());
    MPI_Bcast(&length, 1, MPI_INT, first, m_comm);
    message.resize(static_cast<std::size_t>(length));
    MPI_Bcast(message.data(), length, MPI_CHAR, first, m_comm);
    MPI_Bcast(fields, 4, MPI_DOUBLE, first, m_comm);
    for (std::size_t t = 1; t < view.accounts.size(); ++t) {
        view.accounts[t].own_force.clear();
        view.accounts[t].own_torque.clear();
    }
    for (ForceAccount& a : view.accounts) {
        a.failure = nullptr;
    }
    if (fields[0] < 0.0) {
        throw InternalError(message);
    }
    throw StabilityError(static_cast<StabilityFailure>(static_cast<int>(fields[0])), fields[1],
                         static_cast<std::uint64_t>(fields[2]),
                         static_cast<std::int64_t>(fields[3]), message);
}

} // namespace drumbeat::sim
