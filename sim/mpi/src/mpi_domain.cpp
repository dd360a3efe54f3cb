#include "drumbeat/sim/mpi_domain.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/stability_error.hpp"
#include "mpi_gather.hpp"

#include <algorithm>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

namespace drumbeat::sim {

namespace {

/// Every rank's items, concatenated in rank order (every rank gets all of them).
template <class T>
std::vector<T> all_gather(MPI_Comm comm, const std::vector<T>& mine, std::vector<int>& counts,
                          std::uint64_t& bytes_sent) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    const int bytes = static_cast<int>(mine.size() * sizeof(T));
    counts.assign(static_cast<std::size_t>(size), 0);
    MPI_Allgather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
    std::vector<int> displs(counts.size(), 0);
    for (std::size_t r = 1; r < counts.size(); ++r) {
        displs[r] = displs[r - 1] + counts[r - 1];
    }
    const std::size_t total = static_cast<std::size_t>(displs.back() + counts.back());
    std::vector<T> all(total / sizeof(T));
    MPI_Allgatherv(mine.data(), bytes, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE,
                   comm);
    bytes_sent += static_cast<std::uint64_t>(bytes) * static_cast<std::uint64_t>(size - 1);
    for (int& c : counts) {
        c /= static_cast<int>(sizeof(T));
    }
    return all;
}

/// The table (thread) that holds pair k's record.
std::size_t table_of(std::size_t k, const Partition& partition) {
    std::size_t t = 0;
    while (k >= partition.pair_end(t)) {
        ++t;
    }
    return t;
}

struct PairRecord {
    std::uint64_t pair;
    TrackedContact record;
};

struct WallRecord {
    std::uint64_t particle;
    std::uint64_t active;
    std::array<TrackedWallContact, kWallCount> walls;
};

// Calls take(record) for each record that all_gather brought from a rank other than `rank`
// (counts: the records of each rank, in rank order); returns how many there were.
template <class T, class Take>
std::size_t take_others(const std::vector<T>& all, const std::vector<int>& counts, int rank,
                        Take take) {
    std::size_t at = 0;
    std::size_t taken = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
        const auto count = static_cast<std::size_t>(counts[r]);
        if (static_cast<int>(r) != rank) {
            for (std::size_t m = at; m < at + count; ++m) {
                take(all[m]);
            }
            taken += count;
        }
        at += count;
    }
    return taken;
}

} // namespace

MpiDomain::MpiDomain(MPI_Comm comm, const std::atomic<bool>* local_stop)
    : m_comm(comm), m_local_stop(local_stop), m_ghosts(comm) {
    MPI_Comm_rank(comm, &m_rank);
    MPI_Comm_size(comm, &m_size);
}

void MpiDomain::before_rebuild(const DomainView& view) {
    if (m_pair_mask.empty()) {
        return; // the first build: every rank holds the same state already
    }
    {
        const PhaseTimer timer(times(), DomainPhase::gather);
        m_ghosts.gather(view.particles);
    }
    if (!m_move_records) {
        return;
    }
    const PhaseTimer timer(times(), DomainPhase::pair_records);
    move_pair_records(view);
}

// Each rank's open pair records (those of its pairs) go to every rank; a rank drops the
// records it holds for pairs it did not evaluate (stale since the last rebuild) and takes the
// evaluating rank's. Afterwards every rank holds the same open contacts.
void MpiDomain::move_pair_records(const DomainView& view) {
    ContactStore& store = view.contacts;
    const Partition& partition = view.partition;
    std::vector<PairRecord> mine;
    for (std::size_t t = 0; t < store.tables.size(); ++t) {
        for (std::size_t k = partition.pair_begin(t); k < partition.pair_end(t); ++k) {
            const std::int32_t s = store.slot[k];
            if (s < 0) {
                continue;
            }
            if (m_pair_mask[k] != 0) {
                PairRecord r{};
                r.pair = k;
                std::memcpy(static_cast<void*>(&r.record),
                            &store.tables[t].records[static_cast<std::size_t>(s)],
                            sizeof(TrackedContact));
                mine.push_back(r);
            } else {
                store.tables[t].release(static_cast<std::uint32_t>(s));
                store.slot[k] = -1;
            }
        }
    }
    std::vector<int> counts;
    const auto all = all_gather(m_comm, mine, counts, m_stats.bytes_sent);
    m_stats.moved_pair_records += take_others(all, counts, m_rank, [&](const auto& rec) {
        const auto k = static_cast<std::size_t>(rec.pair);
        ContactTable& table = store.tables[table_of(k, partition)];
        const std::uint32_t s = table.acquire();
        std::memcpy(static_cast<void*>(&table.records[s]), &rec.record, sizeof(TrackedContact));
        store.slot[k] = static_cast<std::int32_t>(s);
    });
}

// The wall records of the particles whose owner changed at this rebuild, from the old owner to
// every rank, keyed by particle index (the same on every rank after the re-sort). `old`: the
// owners by id of the last rebuild.
void MpiDomain::move_wall_records(const DomainView& view, const std::vector<int>& old) {
    ContactStore& store = view.contacts;
    const ParticleState& p = view.particles;
    std::vector<WallRecord> mine;
    for (std::size_t i = 0; i < store.wall_active.size(); ++i) {
        // Every record, open or not: a closed wall record still shapes the next contact
        // (the equality test fails when only the open ones travel).
        const std::uint32_t id = p.id[i];
        if (old[id] == m_rank && m_owner[id] != m_rank) {
            WallRecord r{};
            r.particle = i;
            r.active = store.wall_active[i];
            std::memcpy(static_cast<void*>(r.walls.data()), store.walls[i].data(), sizeof(r.walls));
            mine.push_back(r);
        }
    }
    std::vector<int> counts;
    const auto all = all_gather(m_comm, mine, counts, m_stats.bytes_sent);
    m_stats.moved_wall_records += take_others(all, counts, m_rank, [&](const auto& rec) {
        const auto i = static_cast<std::size_t>(rec.particle);
        store.wall_active[i] = static_cast<std::uint8_t>(rec.active);
        std::memcpy(static_cast<void*>(store.walls[i].data()), rec.walls.data(), sizeof(rec.walls));
    });
}

// Slabs at the particle-count quantiles of z; a pair goes with its particle of smaller id.
void MpiDomain::after_rebuild(const DomainView& view) {
    std::optional<PhaseTimer> timer(std::in_place, times(), DomainPhase::slab_cut);
    ParticleState& p = view.particles;
    const std::size_t n = p.size();
    m_bounds.assign(static_cast<std::size_t>(m_size - 1), 0.0);
    std::vector<double> z(n);
    for (std::size_t i = 0; i < n; ++i) {
        z[i] = p.x[i].z();
    }
    for (int r = 1; r < m_size && n > 0; ++r) {
        const std::size_t at =
            std::min(n - 1, static_cast<std::size_t>(r) * n / static_cast<std::size_t>(m_size));
        std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(at), z.end());
        m_bounds[static_cast<std::size_t>(r - 1)] = z[at];
    }
    std::sort(m_bounds.begin(), m_bounds.end());
    std::vector<int> owner_by_id(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
        owner_by_id[p.id[i]] = static_cast<int>(
            std::upper_bound(m_bounds.begin(), m_bounds.end(), p.x[i].z()) - m_bounds.begin());
    }
    const bool moved = m_owner.size() == n; // m_owner: by id since the last rebuild
    if (moved) {
        for (std::size_t id = 0; id < n; ++id) {
            m_stats.migrations += m_owner[id] != owner_by_id[id] ? 1 : 0;
        }
    }
    m_owner.swap(owner_by_id); // owner_by_id: the last rebuild's now
    if (moved && m_move_records) {
        timer.emplace(times(), DomainPhase::wall_records);
        move_wall_records(view, owner_by_id);
        timer.emplace(times(), DomainPhase::slab_cut);
    }
    m_particle_mask.assign(n, 0);
    m_owned.clear();
    for (std::size_t i = 0; i < n; ++i) {
        m_particle_mask[i] = m_owner[p.id[i]] == m_rank ? 1 : 0;
        if (m_particle_mask[i] != 0) {
            m_owned.push_back(static_cast<std::uint32_t>(i));
        }
    }
    m_stats.owned_particles += m_owned.size();
    const auto pairs = view.neighbours.pairs();
    m_pair_mask.assign(pairs.size(), 0);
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
    m_ghosts.build(owner, pairs, evaluator);
    m_stats.ghost_particles += m_ghosts.ghosts();
    ++m_stats.rebuilds;
    // The step's forces restart: gravity on the owned particles (as Integrator::kick_drift
    // leaves them), zero on the others (their owner holds gravity; a ghost's sum goes back).
    const Vec3 zero = Vec3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        p.f[i] = m_particle_mask[i] != 0 ? p.mass[i] * view.gravity : zero;
        p.t[i] = zero;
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

// The stale test's reduction overlaps the ghosts' exchange, which is made at every step: at a
// stale one the gather of the rebuild brings the same values again.
bool MpiDomain::after_drift(const DomainView& view, bool stale) {
    const PhaseTimer timer(times(), DomainPhase::ghost_forward);
    int mine = stale ? 1 : 0;
    int any = 0;
    MPI_Request request = MPI_REQUEST_NULL;
    MPI_Iallreduce(&mine, &any, 1, MPI_INT, MPI_MAX, m_comm, &request);
    m_stats.bytes_sent += 4ULL * static_cast<std::uint64_t>(m_size - 1);
    if (!m_particle_mask.empty()) {
        m_ghosts.forward(view.particles, request);
    } else {
        MPI_Wait(&request, MPI_STATUS_IGNORE);
    }
    return any != 0;
}

void MpiDomain::exchange_forces(const DomainView& view) {
    ++m_stats.exchanges;
    const PhaseTimer timer(times(), DomainPhase::ghost_reverse);
    if (!m_particle_mask.empty()) {
        m_ghosts.reverse(view.particles);
    }
}

void MpiDomain::gather(const DomainView& view) {
    if (!m_particle_mask.empty()) {
        const PhaseTimer timer(times(), DomainPhase::gather);
        m_ghosts.gather(view.particles);
    }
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

// Every rank's {kinetic, outside, failure, stop}, added in rank order on every rank (the same
// bits everywhere, whatever MPI's reduction order).
void MpiDomain::agree(const DomainView& view, bool& outside, double& kinetic) {
    const PhaseTimer timer(times(), DomainPhase::agree);
    std::exception_ptr failure;
    for (const ForceAccount& a : view.accounts) {
        if (a.failure && !failure) {
            failure = a.failure;
        }
    }
    const double mine[4] = {kinetic, outside ? 1.0 : 0.0, failure ? 1.0 : 0.0,
                            m_local_stop != nullptr && m_local_stop->load() ? 1.0 : 0.0};
    m_agreed.resize(4 * static_cast<std::size_t>(m_size));
    MPI_Allgather(mine, 4, MPI_DOUBLE, m_agreed.data(), 4, MPI_DOUBLE, m_comm);
    m_stats.bytes_sent += 32ULL * static_cast<std::uint64_t>(m_size - 1);
    double sum[4] = {0, 0, 0, 0};
    for (std::size_t r = 0; r < static_cast<std::size_t>(m_size); ++r) {
        for (std::size_t c = 0; c < 4; ++c) {
            sum[c] += m_agreed[4 * r + c];
        }
    }
    kinetic = sum[0];
    outside = sum[1] > 0.0;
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
