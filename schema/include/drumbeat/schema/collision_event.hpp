#pragma once
/// @file collision_event.hpp
/// The collision-event record (schema v1, docs/DESIGN.md §3 and §7).
///
/// One record per contact episode (first touch to separation: kind `closed`) and, for contacts
/// open longer than the scene's segment interval, one record per segment (kind `segment`) so that
/// the energy of enduring contacts lands in the time window and region where it was dissipated.
///
/// Units (SI): time s (simulation time at which the episode or segment ended), position m (lab
/// frame, energy-weighted mean contact point), energies J (dissipated, >= 0), impact speed m/s
/// (normal approach speed at first touch; 0 for segments after the first).
/// The total energy is energy_normal + energy_tangential + energy_rolling (stored on disk as the
/// column `/events/energy`, computed in float in that order).
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace drumbeat::schema {

/// Kind of an event record (`/events/kind`, u1).
enum class EventKind : std::uint8_t {
    closed = 0,  ///< the contact separated; energy of the whole episode (or its last segment)
    segment = 1, ///< the contact is still open; energy of the segment that just ended
};

inline constexpr std::uint8_t kMaxEventKind = 1;

struct CollisionEvent {
    double time;             ///< s, end of the episode or segment
    float position[3];       ///< m, lab frame, energy-weighted mean contact point
    float energy_normal;     ///< J, normal damping work
    float energy_tangential; ///< J, tangential damping + Coulomb slip work
    float energy_rolling;    ///< J, rolling-friction work
    float impact_speed;      ///< m/s, normal approach speed at first touch
    std::uint8_t pair;       ///< index into the run's pair table (/meta/pairs)
    EventKind kind;          ///< closed | segment
    std::uint8_t reserved[2];

    [[nodiscard]] float energy() const noexcept {
        return energy_normal + energy_tangential + energy_rolling;
    }
};

static_assert(std::is_trivially_copyable_v<CollisionEvent>);
static_assert(std::is_standard_layout_v<CollisionEvent>);
static_assert(sizeof(CollisionEvent) == 40, "schema v1 event record is 40 bytes");
static_assert(alignof(CollisionEvent) == 8);

/// Optional particle ids of an event: first and second body of the pair; walls are kWallId.
struct EventIds {
    std::uint32_t first;
    std::uint32_t second;
};
static_assert(sizeof(EventIds) == 8);

inline constexpr std::uint32_t kWallId = 0xFFFFFFFFu;

} // namespace drumbeat::schema
