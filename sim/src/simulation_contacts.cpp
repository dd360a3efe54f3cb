// The pair contact records of Simulation: one compact table per thread (simulation.hpp
// ContactTable), carried through neighbour rebuilds, re-sorts and changes of the thread count.
//
// Why compact: a record is 256 bytes and about one candidate pair in seven touches. Kept aligned
// with the candidate list (as before 2026-12-18) the records of the touching pairs were
// scattered through 13 MB on the paper scene, and the pair loop waited on their cache and TLB
// misses (a third of its time at one prefetch instruction). Packed per thread in pair order
// they fill ~2 MB that the loop walks forwards.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/thread_range.hpp"

#include <algorithm>
#include <exception>
#include <fmt/format.h>

namespace drumbeat::sim {

std::uint32_t Simulation::ContactTable::acquire() {
    if (!released.empty()) {
        const std::uint32_t slot = released.back();
        released.pop_back();
        records[slot] = TrackedContact{};
        return slot;
    }
    if (records.size() >= static_cast<std::size_t>(INT32_MAX)) {
        throw InternalError("more than 2^31 open pair contacts in one thread's table");
    }
    records.emplace_back();
    return static_cast<std::uint32_t>(records.size() - 1);
}

Simulation::TrackedContact* Simulation::pair_record(std::size_t k) {
    const std::int32_t slot = m_pair_slot[k];
    if (slot < 0) {
        return nullptr;
    }
    std::size_t t = 0;
    while (k >= m_pair_split[t + 1]) {
        ++t;
    }
    return &m_contact_tables[t].records[static_cast<std::size_t>(slot)];
}

// Pair ranges of equal expected work: a touching pair costs about fifteen rejected candidates
// (per-thread timings with sim_bench), so pair k weighs 1 + 14·[k has a record]. The split
// depends on the state alone (reproducible); between rebuilds the touching set drifts little.
// With unequal shares (set_thread_shares, balance_by_time) thread t's range ends where the
// cumulative weight reaches Σ_{u≤t} share_u of the total, and its particles are the same
// fraction of the particle list.
void Simulation::split_pairs() {
    constexpr std::size_t kTouchingWeight = 14;
    const std::size_t n_pairs = m_pair_slot.size();
    const auto threads = static_cast<std::size_t>(m_threads);
    const std::size_t n = m_x.size();
    m_pair_split.assign(threads + 1, n_pairs);
    m_pair_split[0] = 0;
    if (m_equal_shares || m_shares.size() != threads) {
        m_particle_split.resize(threads + 1);
        for (std::size_t t = 0; t < threads; ++t) {
            m_particle_split[t] = thread_range(n, static_cast<int>(t), m_threads).first;
        }
        m_particle_split[threads] = n;
    } else {
        m_particle_split = share_bounds(n, m_shares);
    }
    if (threads == 1) {
        return;
    }
    std::size_t total = 0;
    for (const std::int32_t slot : m_pair_slot) {
        total += 1 + (slot >= 0 ? kTouchingWeight : 0);
    }
    std::vector<double> reach(threads, 1.0); // cumulative share at the end of each range
    if (!m_equal_shares && m_shares.size() == threads) {
        double cumulative = 0;
        for (std::size_t t = 0; t < threads; ++t) {
            cumulative += m_shares[t];
            reach[t] = cumulative;
        }
    }
    std::size_t sum = 0;
    std::size_t t = 1;
    for (std::size_t k = 0; k < n_pairs && t < threads; ++k) {
        sum += 1 + (m_pair_slot[k] >= 0 ? kTouchingWeight : 0);
        const auto reached = [&] {
            return m_equal_shares
                       ? sum * threads >= total * t
                       : static_cast<double>(sum) >= reach[t - 1] * static_cast<double>(total);
        };
        while (t < threads && reached()) {
            m_pair_split[t++] = k + 1;
        }
    }
}

void Simulation::pack_contacts(std::span<TrackedContact* const> source) {
    const auto threads = static_cast<std::size_t>(m_threads);
    m_pair_slot.assign(source.size(), -1);
    for (std::size_t k = 0; k < source.size(); ++k) {
        m_pair_slot[k] = source[k] != nullptr ? 0 : -1; // weights for the split
    }
    split_pairs();
    m_contact_tables.resize(threads);
    m_pair_reach.resize(threads);
    // Each thread copies the records of its own range (its table is then in its cache, and
    // mostly read from its own old table), and finds the particles its pairs reach.
    std::vector<std::exception_ptr> errors(threads);
#pragma omp parallel for num_threads(m_threads) if (m_threads > 1) schedule(static, 1)
    for (std::size_t t = 0; t < threads; ++t) {
        try {
            ContactTable& table = m_contact_tables[t];
            table.records.clear();
            table.released.clear();
            for (std::size_t k = m_pair_split[t]; k < m_pair_split[t + 1]; ++k) {
                if (source[k] != nullptr) {
                    m_pair_slot[k] = static_cast<std::int32_t>(table.records.size());
                    table.records.push_back(*source[k]);
                }
            }
            find_pair_reach(t);
        } catch (...) {
            errors[t] = std::current_exception();
        }
    }
    for (const auto& error : errors) {
        if (error) {
            std::rethrow_exception(error);
        }
    }
}

void Simulation::find_pair_reach(std::size_t t) {
    const auto pairs = m_neighbours.pairs();
    std::size_t low = m_x.size();
    std::size_t high = 0;
    for (std::size_t k = m_pair_split[t]; k < m_pair_split[t + 1]; ++k) {
        low = std::min<std::size_t>(low, pairs[k].i); // i < j
        high = std::max<std::size_t>(high, pairs[k].j + std::size_t{1});
    }
    m_pair_reach[t] = {std::min(low, high), high};
}

void Simulation::records_by_pair(std::span<const std::int32_t> slots,
                                 std::vector<TrackedContact*>& out) {
    out.assign(slots.size(), nullptr);
    std::size_t t = 0;
    for (std::size_t k = 0; k < slots.size(); ++k) {
        while (k >= m_scratch_split[t + 1]) {
            ++t;
        }
        if (slots[k] >= 0) {
            out[k] = &m_scratch_tables[t].records[static_cast<std::size_t>(slots[k])];
        }
    }
}

void Simulation::repack_contacts() {
    // The old split is still in m_pair_split and the old tables in m_contact_tables until
    // pack_contacts() overwrites them: copy out first.
    m_scratch_tables.swap(m_contact_tables);
    m_scratch_split = m_pair_split;
    records_by_pair(m_pair_slot, m_scratch_source);
    pack_contacts(m_scratch_source);
}

// Plug-in point for the pair candidates: NeighbourList (Verlet list with skin); compute_forces()
// re-sorts the particles first every sort_every_rebuilds builds. History is carried by
// previous_index(); an open contact missing from the new list (cannot happen while the skin
// criterion holds) is closed here with its current geometry.
void Simulation::rebuild_pairs() {
    m_scratch_slots.swap(m_pair_slot);
    m_scratch_tables.swap(m_contact_tables);
    m_scratch_split = m_pair_split;
    m_neighbours.build(m_x, m_radius);
    const auto pairs = m_neighbours.pairs();
    const auto prev = m_neighbours.previous_index();
    std::vector<TrackedContact*>& old_record = m_scratch_old_records; // by old pair
    records_by_pair(m_scratch_slots, old_record);
    std::vector<TrackedContact*>& source = m_scratch_source;
    source.assign(pairs.size(), nullptr);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        if (prev[k] >= 0) {
            const auto p = static_cast<std::size_t>(prev[k]);
            source[k] = old_record[p];
            old_record[p] = nullptr; // carried
        }
    }
    const auto old_pairs = m_neighbours.previous_pairs();
    for (std::size_t p = 0; p < old_record.size(); ++p) {
        TrackedContact* c = old_record[p];
        if (c != nullptr && c->history.active) {
            const auto [i, j] = old_pairs[p];
            const Vec3 d = m_x[j] - m_x[i];
            process_pair(i, j, d, d.squaredNorm(), *c, m_dt, m_accounts[0]);
            if (c->history.active) {
                throw InternalError(fmt::format(
                    "open contact ({}, {}) is missing from the rebuilt neighbour list", i, j));
            }
        }
    }
    pack_contacts(source);
}

} // namespace drumbeat::sim
