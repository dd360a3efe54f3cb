#pragma once
/// @file force_account.hpp
/// What one thread gathers during one force evaluation of Simulation (docs/DESIGN.md §4 "Threads"):
/// its share of the contact forces and torques, the energy sums of its contacts, the events
/// they closed or segmented, and the first stability failure it met.
///
/// Threads split the pair list (and then the particles, for the walls) into contiguous ranges:
/// fixed equal shares by default, or shares that follow the threads' measured speeds with
/// SimulationOptions::balance_by_time (re-chosen at each rebuild; then a run is reproducible to
/// round-off only). Thread 0 adds its pair forces straight into the engine's force arrays; thread t
/// > 0 into its own per-particle buffers (own_force, own_torque), which the engine adds to the
/// force arrays in thread order after the pair loop and zeroes again. Sums and events are merged in
/// thread order too, so for a fixed thread count a run is bit-for-bit reproducible; a different
/// thread count changes the order of the floating-point sums (rounding only).
#include "drumbeat/schema/collision_event.hpp"
#include "drumbeat/sim/contact_batch.hpp"
#include "drumbeat/sim/vec3.hpp"
#include "drumbeat/sim/wall_contact_store.hpp"

#include <cstdint>
#include <exception>
#include <vector>

namespace drumbeat::sim {

/// Cumulative dissipated energy by mechanism (J).
struct Dissipation {
    double normal = 0;
    double tangential = 0;
    double rolling = 0;
    [[nodiscard]] double total() const noexcept { return normal + tangential + rolling; }
    Dissipation& operator+=(const Dissipation& o) noexcept {
        normal += o.normal;
        tangential += o.tangential;
        rolling += o.rolling;
        return *this;
    }
};

/// An event produced inside the parallel force loop, handed to the EventCollector afterwards.
struct PendingEvent {
    schema::CollisionEvent event;
    schema::EventIds ids;
    double energy; ///< J, in double (for the totals)
};

struct ForceAccount {
    Vec3* force = nullptr;  ///< where this thread adds pair forces (N per particle)
    Vec3* torque = nullptr; ///< N·m per particle
    std::vector<Vec3> own_force, own_torque;
    Dissipation dissipated; ///< J, this evaluation
    double residual = 0;    ///< J, Σ elastic_residual
    double elastic = 0;     ///< J, U_n + U_t of the open contacts
    double drive_work = 0;  ///< J, work of the walls on the particles
    double drum_torque = 0; ///< N·m, about +z
    double kinetic = 0;     ///< J, Σ ½ m v² + ½ I ω² of this thread's particles (second kick)
    /// s in the step's loops since the last rebalance (balance_by_time; not a per-step sum)
    double busy = 0;
    std::vector<PendingEvent> events;
    std::vector<std::uint32_t> touching; ///< scratch: pairs of this thread's range to evaluate
    std::vector<std::uint32_t> at_walls; ///< scratch: 8·particle + wall mask (bit k: wall k)
    ContactBatch batch;                  ///< scratch: the pairs being evaluated together
    /// The wall contacts this thread opened and the slots of those it closed, this evaluation
    /// (WallContactStore::settle takes them after the loop); fresh_wall: a zeroed record a new
    /// contact is evaluated in.
    std::vector<OpenedWall> opened_walls;
    std::vector<std::int32_t> closed_walls;
    TrackedWallContact fresh_wall;
    std::exception_ptr failure; ///< the first error this thread met (its loop then stopped)

    void clear_sums() noexcept {
        dissipated = {};
        residual = elastic = drive_work = drum_torque = 0;
        failure = nullptr;
    }
};

} // namespace drumbeat::sim
