#include "drumbeat/sim/wall_contact_store.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/particle_state.hpp"
#include "drumbeat/sim/thread_range.hpp"
#include "drumbeat/sim/vector_capacity.hpp"

#include <omp.h>

namespace drumbeat::sim {

namespace {
constexpr WallContactStore::Slots kNoSlots = {WallContactStore::kNone, WallContactStore::kNone,
                                              WallContactStore::kNone};
static_assert(kWallCount == 3);
} // namespace

void WallContactStore::add_particle() {
    m_slots.push_back(kNoSlots);
    active.push_back(0);
}

void WallContactStore::reset(std::size_t n) {
    std::vector<TrackedWallContact>().swap(m_records); // (= {} would keep its capacity)
    std::vector<std::int32_t>().swap(m_released);
    m_slots.assign(n, kNoSlots);
    active.assign(n, 0);
}

const TrackedWallContact* WallContactStore::find(std::size_t i, std::size_t w) const noexcept {
    const std::int32_t s = m_slots[i][w];
    return s == kNone ? nullptr : &m_records[static_cast<std::size_t>(s)];
}

std::int32_t WallContactStore::acquire() {
    if (!m_released.empty()) {
        const std::int32_t s = m_released.back();
        m_released.pop_back();
        return s;
    }
    if (m_records.size() >= static_cast<std::size_t>(INT32_MAX)) {
        throw InternalError("more than 2^31 open wall contacts");
    }
    m_records.emplace_back();
    return static_cast<std::int32_t>(m_records.size() - 1);
}

// A released record is zeroed: its history inactive, so that no sum over the pool could count it.
void WallContactStore::release(std::int32_t s) {
    m_records[static_cast<std::size_t>(s)] = TrackedWallContact{};
    m_released.push_back(s);
}

void WallContactStore::put(std::size_t i, std::size_t w, const TrackedWallContact& c) {
    std::int32_t& s = m_slots[i][w];
    if (s == kNone) {
        s = acquire();
    }
    m_records[static_cast<std::size_t>(s)] = c;
    active[i] = static_cast<std::uint8_t>(active[i] | (1U << w));
}

void WallContactStore::clear(std::size_t i) {
    for (std::int32_t& s : m_slots[i]) {
        if (s != kNone) {
            release(s);
            s = kNone;
        }
    }
    active[i] = 0;
}

void WallContactStore::settle(std::vector<OpenedWall>& opened, std::vector<std::int32_t>& closed) {
    for (const std::int32_t s : closed) {
        release(s);
    }
    closed.clear();
    for (const OpenedWall& o : opened) {
        const std::int32_t s = acquire();
        m_records[static_cast<std::size_t>(s)] = o.record;
        m_slots[o.particle][o.wall] = s;
    }
    opened.clear();
}

void WallContactStore::permute(std::span<const std::uint32_t> order, int threads) {
    const std::size_t n = m_slots.size();
    m_slots_scratch.resize(n);
    m_active_scratch.resize(n);
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
        const auto [k0, k1] = thread_range(n, threads > 1 ? omp_get_thread_num() : 0, threads);
        gather_range(m_slots, order, m_slots_scratch, k0, k1);
        gather_range(active, order, m_active_scratch, k0, k1);
    }
    m_slots.swap(m_slots_scratch);
    active.swap(m_active_scratch);
}

std::size_t WallContactStore::open_contacts() const noexcept {
    return m_records.size() - m_released.size();
}

double WallContactStore::open_energy(double start) const {
    double e = start;
    for (const Slots& slots : m_slots) {
        for (const std::int32_t s : slots) {
            e += s == kNone ? 0.0 : m_records[static_cast<std::size_t>(s)].episode.energy();
        }
    }
    return e;
}

void WallContactStore::restart_episodes(double t) {
    for (const Slots& slots : m_slots) {
        for (const std::int32_t s : slots) {
            if (s != kNone) {
                m_records[static_cast<std::size_t>(s)].episode.begin(t, 0.0);
            }
        }
    }
}

void WallContactStore::keep(std::span<const std::uint32_t> order) {
    keep_rows(m_slots, order);
    keep_rows(active, order);
}

void WallContactStore::reserve_more(std::size_t more) {
    sim::reserve_more(m_slots, more);
    sim::reserve_more(active, more);
}

void WallContactStore::release_spare() {
    sim::release_spare(m_slots);
    sim::release_spare(active);
    release_scratch(m_slots_scratch, m_slots.size());
    release_scratch(m_active_scratch, m_slots.size());
}

} // namespace drumbeat::sim
