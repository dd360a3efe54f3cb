// MpiDomain's records at a neighbour rebuild (mpi_domain.hpp): the open pair contacts handed to
// the rank that evaluates their pair next, and the wall records of the particles that change
// owner sent to their new owner.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "mpi_gather.hpp"

#include <algorithm>
#include <cstring>
#include <fmt/format.h>

namespace drumbeat::sim {

namespace {

struct WallRecord {
    std::uint64_t particle;
    std::uint64_t active;
    std::array<TrackedWallContact, kWallCount> walls;
};

// Calls take(record) for each record that all_gather brought from a rank other than `rank`
// (counts: the records of each rank, in rank order); returns how many there were.
template <class T, class Take>
std::size_t take_others(std::vector<T>& all, const std::vector<int>& counts, int rank, Take take) {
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

// Pairs are named by their particles' indices, the same on every rank (the replicated arrays
// are re-sorted alike). A record this rank holds for a pair another rank evaluates now (one of
// its particles changed slab) goes to every rank, and the evaluating rank takes it into its
// new list; the records are few (the pairs of the particles that changed owner).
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
    // Before the first rebuild's masks every rank holds every record (a start, a restore):
    // each keeps its own pairs' and nothing travels.
    const bool send = m_divided && m_move_records;
    std::vector<PairRecord> out;
    std::vector<Missing> missing;
    for (std::size_t k = 0; k < source.size(); ++k) {
        if (source[k] != nullptr && evaluator(pairs[k]) != m_rank) {
            if (send) {
                out.push_back({pairs[k], *source[k]});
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
            out.push_back({old_pairs[q], *left[q]});
        }
    }
    if (!send) {
        return missing;
    }
    std::vector<int> counts;
    m_received = all_gather(m_comm, out, counts, m_stats.bytes_sent);
    take_others(m_received, counts, m_rank, [&](PairRecord& rec) {
        if (evaluator(rec.pair) != m_rank) {
            return;
        }
        ++m_stats.moved_pair_records;
        const auto* at = std::lower_bound(pairs.data(), pairs.data() + pairs.size(), rec.pair);
        if (at == pairs.data() + pairs.size() || !(*at == rec.pair)) {
            missing.push_back({rec.pair, &rec.record});
            return;
        }
        TrackedContact*& slot = source[static_cast<std::size_t>(at - pairs.data())];
        if (slot != nullptr) {
            throw InternalError(fmt::format("pair ({}, {}): a contact record from two ranks",
                                            rec.pair.i, rec.pair.j));
        }
        slot = &rec.record;
    });
    return missing;
}

// The wall records of the particles whose owner changed at this rebuild, from the old owner to
// every rank, keyed by particle index (the same on every rank after the re-sort): every
// record, open or not, as a closed wall record still shapes the next contact (the equality
// test fails when only the open ones travel).
void MpiDomain::move_wall_records(const DomainView& view) {
    ContactStore& store = view.contacts;
    const ParticleState& p = view.particles;
    std::vector<WallRecord> mine;
    for (std::size_t i = 0; i < store.wall_active.size(); ++i) {
        const std::uint32_t id = p.id[i];
        if (m_old_owner[id] == m_rank && m_owner[id] != m_rank) {
            WallRecord r{};
            r.particle = i;
            r.active = store.wall_active[i];
            std::memcpy(static_cast<void*>(r.walls.data()), store.walls[i].data(), sizeof(r.walls));
            mine.push_back(r);
        }
    }
    std::vector<int> counts;
    auto all = all_gather(m_comm, mine, counts, m_stats.bytes_sent);
    m_stats.moved_wall_records += take_others(all, counts, m_rank, [&](const WallRecord& rec) {
        const auto i = static_cast<std::size_t>(rec.particle);
        store.wall_active[i] = static_cast<std::uint8_t>(rec.active);
        std::memcpy(static_cast<void*>(store.walls[i].data()), rec.walls.data(), sizeof(rec.walls));
    });
}

} // namespace drumbeat::sim
