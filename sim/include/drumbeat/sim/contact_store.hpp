#pragma once
/// @file contact_store.hpp
/// ContactStore: the state every open contact carries from step to step: its history (the
/// previous force sample, contact_model.hpp) and its episode (the energy since its last event,
/// contact_episode.hpp), for the pairs and for the three walls of each particle.
///
/// Pair contacts live in one compact table per owner of a pair range (Partition): dense, in
/// pair order after each rebuild, so the pair loop walks them forwards; a new contact takes a
/// released slot or one at the end until the next rebuild. Why compact: a record is 256 bytes
/// and about one candidate pair in seven touches; kept aligned with the candidate list, the
/// records of the touching pairs would be scattered through the whole list (13 MB on the paper
/// scene) and the pair loop would wait on their cache and TLB misses, where packed per thread
/// they fill about 2 MB. slot[k] (aligned with the pair list) is pair k's slot in the table of
/// its owner, or −1: the pair loop rejects the many candidates that neither touch nor were
/// touching without loading any record.
///
/// Wall contacts are per particle and wall, sparse (walls, wall_contact_store.hpp); their slots
/// move with the particles (permute_walls).
#include "drumbeat/sim/contact_episode.hpp"
#include "drumbeat/sim/contact_model.hpp"
#include "drumbeat/sim/drum_walls.hpp"
#include "drumbeat/sim/pair_ij.hpp"
#include "drumbeat/sim/partition.hpp"
#include "drumbeat/sim/wall_contact_store.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace drumbeat::sim {

/// A pair contact fills exactly four cache lines (160 + 72 bytes, aligned), the unit the pair
/// loop prefetches.
struct alignas(64) TrackedContact {
    ContactHistory history;
    ContactEpisode episode;
};

/// The records of the pair contacts open in one owner's range of the pair list. One cache line
/// or more each: two tables side by side in one line would make every acquire/release of one
/// thread (writing its vectors' ends) evict the other thread's copy (false sharing).
struct alignas(64) ContactTable {
    std::vector<TrackedContact> records;
    std::vector<std::uint32_t> released;
    /// A zeroed record's slot: a released one, else a new one at the end.
    std::uint32_t acquire();
    void release(std::uint32_t slot) { released.push_back(slot); }
};

class ContactStore {
public:
    std::vector<std::int32_t> slot;   ///< by pair: the slot in its owner's table, or −1
    std::vector<ContactTable> tables; ///< one per owner (Partition thread)
    WallContactStore walls;           ///< by particle and wall: the open contacts' records

    /// The wall records of one more particle (none open).
    void add_particle();
    /// Pair k's record, or null (not in contact).
    [[nodiscard]] TrackedContact* pair_record(std::size_t k, const Partition& partition);

    /// Splits the pair list (partition.split, weights from source) and moves the records of
    /// the open contacts (source[k]: pair k's record, or null) into one table per owner, in
    /// pair order; each owner copies its own range and finds its reach.
    void pack(std::span<TrackedContact* const> source, Partition& partition,
              std::span<const PairIJ> pairs, std::size_t n);
    /// pack() of the current records, for a new thread count or new shares: partition still
    /// holds the bounds the tables were packed with.
    void repack(Partition& partition, std::span<const PairIJ> pairs, std::size_t n);

    /// A neighbour rebuild in three steps. set_aside(): before the list is rebuilt, the slots,
    /// tables and bounds move aside. carry(prev): after, the new list's records (prev[k]: pair
    /// k's index in the old list, or −1) in source(); returns the old records nothing carried
    /// (by old pair; null where none), for the caller to close. Then pack(source(), ...).
    void set_aside(const Partition& partition);
    std::span<TrackedContact* const> carry(std::span<const std::int32_t> prev);
    [[nodiscard]] std::span<TrackedContact* const> source() const { return m_source; }
    /// The same, for a decomposition to hand records over (DomainHooks::hand_over) before pack.
    [[nodiscard]] std::span<TrackedContact*> source() { return m_source; }

    /// After the particles moved to new labels (relabel[old] = new): a pair whose labels are
    /// now in the other order (the list keeps i < j) swaps bodies 1 and 2, so the history's
    /// vectors from 1 to 2 change sign and the rolling torques swap. (A pair history keeps no
    /// torque_2: it enters work_on_2, which counts for walls alone.) Call before the list
    /// relabels its pairs.
    void flip_relabelled(std::span<const std::uint32_t> relabel, std::span<const PairIJ> pairs,
                         const Partition& partition);
    /// A pair record's bodies 1 and 2 swapped (as flip_relabelled does to a relabelled pair).
    /// After pack(): the old tables and the carry's buffers released (after the particles
    /// shrank: a decomposed rank's first rebuild from all N); the next rebuild allocates anew.
    void release_spare();
    static void flip(TrackedContact& c);
    /// The wall records follow ParticleState::permute(order).
    void permute_walls(std::span<const std::uint32_t> order, int threads);

    [[nodiscard]] std::size_t open_contacts() const;
    /// Σ episode energy of the open contacts (J).
    [[nodiscard]] double open_energy() const;
    /// Every episode restarts at time t (the clock's reset after settling).
    void restart_episodes(double t);

private:
    /// For each pair k of a list with the given slots, split by m_old_bounds into m_old_tables:
    /// its record, or null.
    void records_by_pair(std::span<const std::int32_t> slots, std::vector<TrackedContact*>& out);

    std::vector<ContactTable> m_old_tables;
    std::vector<std::int32_t> m_old_slots;
    std::vector<std::size_t> m_old_bounds;
    std::vector<TrackedContact*> m_source;
    std::vector<TrackedContact*> m_old_records;
};

} // namespace drumbeat::sim
