// MpiDomain's records at a neighbour rebuild (mpi_domain.hpp): the open pair contacts handed to
// the rank that evaluates their pair next, and the wall records of the particles that change
// owner sent to their new owner.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "mpi_gather.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace drumbeat::sim {

namespace {

struct WallRecord {
    std::uint64_t particle;
    std::uint64_t active;
    std::array<TrackedWallContact, kWallCount> walls;
};

} // namespace

// Pairs are named by their particles' ids (a rank's index order is its own), the record
// oriented from the smaller id to the larger. A record this rank holds for a pair another rank
// evaluates now (one of its particles changed slab) goes to that rank alone (every rank knows
// every owner by id, so the sender knows the evaluator: the owner of the smaller id), which
// takes it into its new list, in its own orientation; the records are few (the pairs of the
// particles that changed owner).
std::vector<DomainHooks::Missing> MpiDomain::hand_over(const DomainView& view,
                                                       std::span<TrackedContact*> source,
                                                       std::span<TrackedContact* const> left,
                                                       std::span<const PairIJ> old_pairs) {
    const PhaseTimer timer(times(), DomainPhase::pair_records);
    const ParticleState& p = view.particles;
    const auto pairs = view.neighbours.pairs();
    auto evaluator = [&](PairIJ q) {
        return m_owner[std::min(p.id[q.i], p.id[q.j])]; // the owner of its smaller id
    };
    // Before the first rebuild's masks every rank holds every record (a start, a restore that
    // kept every particle): each keeps its own pairs' and nothing travels. A restore that kept
    // each rank's region gave each the records of the pairs whose smaller id it owned.
    const bool send = (m_divided || m_restored) && m_move_records;
    std::vector<std::vector<PairRecord>> out(static_cast<std::size_t>(m_size));
    std::vector<Missing> missing;
    auto named = [&](PairIJ q, const TrackedContact& c) {
        PairRecord r{p.id[q.i], p.id[q.j], c};
        if (r.first > r.second) {
            std::swap(r.first, r.second);
            ContactStore::flip(r.record);
        }
        return r;
    };
    for (std::size_t k = 0; k < source.size(); ++k) {
        if (source[k] != nullptr && evaluator(pairs[k]) != m_rank) {
            if (send) {
                out[static_cast<std::size_t>(evaluator(pairs[k]))].push_back(
                    named(pairs[k], *source[k]));
            }
            source[k] = nullptr;
        }
    }
    for (std::size_t q = 0; q < left.size(); ++q) {
        if (left[q] == nullptr || !left[q]->history.active) {
            continue;
        }
        if (evaluator(old_pairs[q]) == m_rank) {
            missing.push_back({old_pairs[q], left[q]});
        } else if (send) {
            out[static_cast<std::size_t>(evaluator(old_pairs[q]))].push_back(
                named(old_pairs[q], *left[q]));
        }
    }
    if (!send) {
        return missing;
    }
    m_received = all_to_all(m_comm, out, m_stats.bytes_sent);
    index_by_id(p);
    for (PairRecord& rec : m_received) {
        if (m_owner[rec.first] != m_rank) {
            throw InternalError(fmt::format("particles {} and {}: a contact record sent to rank "
                                            "{}, which does not evaluate their pair",
                                            rec.first, rec.second, m_rank));
        }
        ++m_stats.moved_pair_records;
        const std::uint32_t a = m_index[rec.first];
        const std::uint32_t b = m_index[rec.second];
        if (a == kNotHeld || b == kNotHeld) {
            throw InternalError(fmt::format("particles {} and {}: a contact record sent to rank "
                                            "{}, which does not hold both",
                                            rec.first, rec.second, m_rank));
        }
        if (a > b) {
            ContactStore::flip(rec.record); // this rank's pair runs from b to a
        }
        const PairIJ pair{std::min(a, b), std::max(a, b)};
        const auto* at = std::lower_bound(pairs.data(), pairs.data() + pairs.size(), pair);
        if (at == pairs.data() + pairs.size() || !(*at == pair)) {
            missing.push_back({pair, &rec.record});
            continue;
        }
        TrackedContact*& slot = source[static_cast<std::size_t>(at - pairs.data())];
        if (slot != nullptr) {
            throw InternalError(fmt::format("particles {} and {}: a contact record from two ranks",
                                            rec.first, rec.second));
        }
        slot = &rec.record;
    }
    return missing;
}

void MpiDomain::index_by_id(const ParticleState& p) {
    m_index.assign(std::max(m_count, p.size()), kNotHeld);
    for (std::size_t i = 0; i < p.size(); ++i) {
        m_index[p.id[i]] = static_cast<std::uint32_t>(i);
    }
}

// The wall records of the particles whose owner changed at this rebuild, from the old owner to
// the new one alone (point to point, in id order: both know the old and new owners by id, so
// the receiver knows how many come and which), named by the particle's id: its three walls,
// the open ones' records (a zero record for the others), which replace whatever the receiver
// held for it; the old owner releases its own after it (before_rebuild). m_index is current
// (before_rebuild made it, take_region added the appended). (The equality test fails when
// nothing travels, or when the receiver keeps its old records.)
void MpiDomain::move_wall_records(const DomainView& view) {
    ContactStore& store = view.contacts;
    const std::size_t n = m_owner.size();
    const auto ranks = static_cast<std::size_t>(m_size);
    std::vector<std::vector<WallRecord>> out(ranks), in(ranks);
    for (std::size_t id = 0; id < n; ++id) {
        const int from = m_old_owner[id];
        const int to = m_owner[id];
        if (from == to) {
            continue;
        }
        if (from == m_rank) {
            const std::uint32_t i = m_index[id];
            WallRecord r{};
            r.particle = id;
            r.active = store.walls.active[i];
            for (std::size_t w = 0; w < kWallCount; ++w) {
                const TrackedWallContact* found = store.walls.find(i, w);
                r.walls[w] = found != nullptr ? *found : TrackedWallContact{};
            }
            out[static_cast<std::size_t>(to)].push_back(r);
        } else if (to == m_rank) {
            in[static_cast<std::size_t>(from)].emplace_back();
        }
    }
    constexpr int kTag = 0x776c; // the wall records of a rebuild
    std::vector<MPI_Request> requests;
    for (std::size_t s = 0; s < ranks; ++s) {
        if (!in[s].empty()) {
            requests.emplace_back();
            MPI_Irecv(in[s].data(), static_cast<int>(in[s].size() * sizeof(WallRecord)), MPI_BYTE,
                      static_cast<int>(s), kTag, m_comm, &requests.back());
        }
    }
    for (std::size_t s = 0; s < ranks; ++s) {
        if (!out[s].empty()) {
            const std::size_t bytes = out[s].size() * sizeof(WallRecord);
            requests.emplace_back();
            MPI_Isend(out[s].data(), static_cast<int>(bytes), MPI_BYTE, static_cast<int>(s), kTag,
                      m_comm, &requests.back());
            m_stats.bytes_sent += bytes;
        }
    }
    MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    for (const auto& from : in) {
        for (const WallRecord& rec : from) {
            const std::uint32_t i = m_index[rec.particle];
            store.walls.clear(i);
            for (std::size_t w = 0; w < kWallCount; ++w) {
                if ((rec.active & (1U << w)) != 0) {
                    store.walls.put(i, w, rec.walls[w]);
                }
            }
            ++m_stats.moved_wall_records;
        }
    }
}

} // namespace drumbeat::sim
