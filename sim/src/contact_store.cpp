#include "drumbeat/sim/contact_store.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/particle_state.hpp"
#include "drumbeat/sim/thread_range.hpp"
#include "drumbeat/sim/vector_capacity.hpp"

#include <exception>
#include <omp.h>
#include <utility>

namespace drumbeat::sim {

std::uint32_t ContactTable::acquire() {
    if (!released.empty()) {
        const std::uint32_t s = released.back();
        released.pop_back();
        records[s] = TrackedContact{};
        return s;
    }
    if (records.size() >= static_cast<std::size_t>(INT32_MAX)) {
        throw InternalError("more than 2^31 open pair contacts in one thread's table");
    }
    records.emplace_back();
    return static_cast<std::uint32_t>(records.size() - 1);
}

void ContactStore::add_particle() {
    walls.add_particle();
}

TrackedContact* ContactStore::pair_record(std::size_t k, const Partition& partition) {
    const std::int32_t s = slot[k];
    if (s < 0) {
        return nullptr;
    }
    std::size_t t = 0;
    while (k >= partition.pair_end(t)) {
        ++t;
    }
    return &tables[t].records[static_cast<std::size_t>(s)];
}

void ContactStore::pack(std::span<TrackedContact* const> source, Partition& partition,
                        std::span<const PairIJ> pairs, std::size_t n) {
    const int threads = partition.threads();
    const auto owners = static_cast<std::size_t>(threads);
    slot.assign(source.size(), -1);
    for (std::size_t k = 0; k < source.size(); ++k) {
        slot[k] = source[k] != nullptr ? 0 : -1; // weights for the split
    }
    partition.split(slot, n);
    tables.resize(owners);
    // Each thread copies the records of its own range (its table is then in its cache, and
    // mostly read from its own old table), and finds the particles its pairs reach.
    std::vector<std::exception_ptr> errors(owners);
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static, 1)
    for (std::size_t t = 0; t < owners; ++t) {
        try {
            ContactTable& table = tables[t];
            table.records.clear();
            table.released.clear();
            // Room for the records and an eighth more for the contacts that open before the
            // next rebuild: not grown by doubling (a copy of the table at its first new contact).
            std::size_t open = 0;
            for (std::size_t k = partition.pair_begin(t); k < partition.pair_end(t); ++k) {
                open += source[k] != nullptr ? 1 : 0;
            }
            table.records.reserve(open + open / 8 + 16);
            for (std::size_t k = partition.pair_begin(t); k < partition.pair_end(t); ++k) {
                if (source[k] != nullptr) {
                    slot[k] = static_cast<std::int32_t>(table.records.size());
                    table.records.push_back(*source[k]);
                }
            }
            partition.find_reach(t, pairs, n);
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

void ContactStore::records_by_pair(std::span<const std::int32_t> slots,
                                   std::vector<TrackedContact*>& out) {
    out.assign(slots.size(), nullptr);
    std::size_t t = 0;
    for (std::size_t k = 0; k < slots.size(); ++k) {
        while (k >= m_old_bounds[t + 1]) {
            ++t;
        }
        if (slots[k] >= 0) {
            out[k] = &m_old_tables[t].records[static_cast<std::size_t>(slots[k])];
        }
    }
}

void ContactStore::repack(Partition& partition, std::span<const PairIJ> pairs, std::size_t n) {
    // The old tables and bounds stay readable until pack() overwrites them: copy out first.
    m_old_tables.swap(tables);
    const auto bounds = partition.pair_bounds();
    m_old_bounds.assign(bounds.begin(), bounds.end());
    records_by_pair(slot, m_source);
    pack(m_source, partition, pairs, n);
}

void ContactStore::set_aside(const Partition& partition) {
    m_old_slots.swap(slot);
    m_old_tables.swap(tables);
    const auto bounds = partition.pair_bounds();
    m_old_bounds.assign(bounds.begin(), bounds.end());
}

std::span<TrackedContact* const> ContactStore::carry(std::span<const std::int32_t> prev) {
    records_by_pair(m_old_slots, m_old_records); // by old pair
    m_source.assign(prev.size(), nullptr);
    for (std::size_t k = 0; k < prev.size(); ++k) {
        if (prev[k] >= 0) {
            const auto p = static_cast<std::size_t>(prev[k]);
            m_source[k] = m_old_records[p];
            m_old_records[p] = nullptr; // carried
        }
    }
    return m_old_records;
}

void ContactStore::release_spare() {
    std::vector<ContactTable>().swap(m_old_tables);
    std::vector<std::int32_t>().swap(m_old_slots);
    std::vector<TrackedContact*>().swap(m_source);
    std::vector<TrackedContact*>().swap(m_old_records);
    for (ContactTable& t : tables) {
        sim::release_spare(t.records);
        sim::release_spare(t.released);
    }
    sim::release_spare(slot);
}

void ContactStore::flip_relabelled(std::span<const std::uint32_t> relabel,
                                   std::span<const PairIJ> pairs, const Partition& partition) {
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        TrackedContact* c = pair_record(k, partition);
        if (c != nullptr && relabel[pairs[k].i] > relabel[pairs[k].j]) {
            flip(*c);
        }
    }
}

void ContactStore::flip(TrackedContact& c) {
    ContactHistory& h = c.history;
    h.tangential = -h.tangential;
    h.normal = -h.normal;
    h.ft = -h.ft;
    std::swap(h.roll_1, h.roll_2);
}

void ContactStore::permute_walls(std::span<const std::uint32_t> order, int threads) {
    walls.permute(order, threads);
}

std::size_t ContactStore::open_contacts() const {
    std::size_t n = 0;
    for (const auto& table : tables) { // released slots are inactive
        for (const auto& c : table.records) {
            n += c.history.active ? 1 : 0;
        }
    }
    return n + walls.open_contacts();
}

double ContactStore::open_energy() const {
    double e = 0;
    for (const auto& table : tables) {
        for (const auto& c : table.records) {
            e += c.history.active ? c.episode.energy() : 0.0;
        }
    }
    return walls.open_energy(e);
}

void ContactStore::restart_episodes(double t) {
    for (auto& table : tables) {
        for (auto& c : table.records) {
            c.episode.begin(t, 0.0);
        }
    }
    walls.restart_episodes(t);
}

} // namespace drumbeat::sim
