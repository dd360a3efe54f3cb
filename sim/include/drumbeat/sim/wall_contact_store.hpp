#pragma once
/// @file wall_contact_store.hpp
/// WallContactStore: the records of the particles' open contacts with the drum's three walls
/// (cylinder, low cap, high cap), kept sparse: by particle, one byte of open bits (active, bit
/// w: wall w) and one slot a wall into a pool of records (280 bytes each: the contact's history,
/// its drum torque and its episode); a wall without an open contact has no record.
///
/// Why sparse: a record per particle and wall (3 × 256 bytes, and as much again as the re-sort's
/// scratch) was 1.5 of the engine's 1.95 kB a particle, while in a drum only the particles of
/// the outer layer and against the caps touch a wall (a few per cent of a deep bed). A contact
/// that closes leaves nothing behind: its history is zero once separated (contact_model.hpp),
/// so the next contact of that wall starts from a fresh record, as from the closed one.
///
/// The force loop's threads each walk their own particles: a thread reads and updates the
/// records of its particles' open contacts in place and marks a closed one's slot free
/// (forget); the contacts it opens it keeps aside (OpenedWall), and settle() stores them and
/// releases the freed slots after the loop, in thread order (the pool changes in one thread
/// only).
#include "drumbeat/sim/contact_episode.hpp"
#include "drumbeat/sim/contact_model.hpp"
#include "drumbeat/sim/drum_walls.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace drumbeat::sim {

/// A wall contact adds the drum's torque history (its drive work).
struct TrackedWallContact {
    WallContactHistory history;
    ContactEpisode episode;
};

/// A wall contact opened by a thread of the force loop, until WallContactStore::settle.
struct OpenedWall {
    std::uint32_t particle;
    std::uint32_t wall;
    TrackedWallContact record;
};

class WallContactStore {
public:
    static constexpr std::int32_t kNone = -1;
    using Slots = std::array<std::int32_t, kWallCount>;

    /// By particle: bit w set, wall contact w open (its record stored).
    std::vector<std::uint8_t> active;

    /// One more particle, none of its walls open.
    void add_particle();
    /// Room for `more` particles (vector_capacity.hpp reserve_more).
    void reserve_more(std::size_t more);
    /// The per-particle arrays' and scratch's capacity brought near the length (after a
    /// selection, vector_capacity.hpp).
    void release_spare();
    /// `n` particles, no wall open (the pool emptied and its memory released).
    void reset(std::size_t n);
    [[nodiscard]] std::size_t size() const noexcept { return m_slots.size(); }

    /// Particle i's record of wall w, or null (no open contact).
    [[nodiscard]] const TrackedWallContact* find(std::size_t i, std::size_t w) const noexcept;
    /// Particle i's record of wall w replaced or stored, its bit set (between loops).
    void put(std::size_t i, std::size_t w, const TrackedWallContact& c);
    /// Particle i's records released and its bits cleared (between loops).
    void clear(std::size_t i);

    // The force loop (each thread its own particles).
    [[nodiscard]] std::int32_t slot(std::size_t i, std::size_t w) const noexcept {
        return m_slots[i][w];
    }
    [[nodiscard]] TrackedWallContact& record(std::int32_t s) noexcept {
        return m_records[static_cast<std::size_t>(s)];
    }
    /// Particle i's slot of wall w emptied (its contact closed); the caller hands the slot to
    /// settle().
    void forget(std::size_t i, std::size_t w) noexcept { m_slots[i][w] = kNone; }
    /// After the loop, one thread at a time: the contacts a thread opened stored, the slots
    /// it emptied released; both lists cleared.
    void settle(std::vector<OpenedWall>& opened, std::vector<std::int32_t>& closed);

    /// The slots and bits follow ParticleState::permute(order) (the records stay in place).
    void permute(std::span<const std::uint32_t> order, int threads);
    /// The slots and bits follow ParticleState::keep(order); a particle left out must hold no
    /// record (its slots are dropped).
    void keep(std::span<const std::uint32_t> order);

    /// Open contacts.
    [[nodiscard]] std::size_t open_contacts() const noexcept;
    /// start + Σ episode energy of the open contacts (J), added by particle and wall.
    [[nodiscard]] double open_energy(double start = 0.0) const;
    /// Every open contact's episode restarts at time t.
    void restart_episodes(double t);
    /// Records the pool holds (the open ones and the released slots).
    [[nodiscard]] std::size_t pool_size() const noexcept { return m_records.size(); }

private:
    std::int32_t acquire();
    void release(std::int32_t s);

    std::vector<Slots> m_slots; ///< by particle
    std::vector<TrackedWallContact> m_records;
    std::vector<std::int32_t> m_released;
    std::vector<Slots> m_slots_scratch;
    std::vector<std::uint8_t> m_active_scratch;
};

} // namespace drumbeat::sim
