#pragma once
/// @file integrator.hpp
/// Integrator: velocity Verlet over a range of particles (kick ½Δt, drift Δt, forces, kick
/// ½Δt), chosen over symplectic Euler because it is second order at the same cost (one force
/// evaluation per step) and its energy identity is exact per step: with the same force sample
/// used by the two half kicks around it, ΔE_kin over a step equals the trapezoid work of the two
/// samples, which is what the contact model accounts (contact_model.hpp). The contact model
/// sees the half-step velocities.
///
/// Each pass works on [begin, end) only, so that the owners of a Partition run them side by
/// side; they are compiled for two instruction sets (hot_clones.hpp) and throw nothing.
#include "drumbeat/sim/drum_walls.hpp"
#include "drumbeat/sim/particle_state.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <cstddef>
#include <cstdint>
#include <span>

namespace drumbeat::sim {

struct Integrator {
    /// F = m g, T = 0 for every particle, on `threads` threads.
    static void reset_forces(ParticleState& p, const Vec3& gravity, int threads);
    /// First half kick and drift of [begin, end) with the forces of the last sample, which then
    /// restart from gravity (F = m g, T = 0). Returns whether a particle moved more than
    /// √limit2 from x_build (its position at the neighbour build: the list is stale), in the
    /// same pass.
    static bool kick_drift(ParticleState& p, std::size_t begin, std::size_t end, double dt,
                           const Vec3& gravity, const Vec3* x_build, double limit2) noexcept;
    /// Second half kick of [begin, end) with the new forces. kinetic = Σ ½ m v² + ½ I ω² of
    /// the range (J); returns whether a centre lies outside the drum. One test per particle
    /// suffices for the stability guard: a non-finite position fails the drum's bounds (every
    /// comparison with NaN is false), a non-finite v or ω makes the kinetic sum non-finite.
    static bool second_kick(ParticleState& p, const DrumWalls& walls, std::size_t begin,
                            std::size_t end, double dt, double& kinetic) noexcept;
    /// kick_drift and second_kick of the particles `owned` (indices: those a rank owns,
    /// domain_hooks.hpp); the others are left as they are. kick_drift_owned tests the
    /// displacement only when x_build is not null (otherwise it returns false).
    static bool kick_drift_owned(ParticleState& p, std::span<const std::uint32_t> owned, double dt,
                                 const Vec3& gravity, const Vec3* x_build, double limit2) noexcept;
    /// With `next`: also whether the next step's kick_drift (the same two lines, on these
    /// velocities and forces, which nothing changes before it) takes a particle more than
    /// √next.limit2 from next.x_build: the stale test of the next step, known one step early.
    struct NextDrift {
        const Vec3* x_build = nullptr;
        double limit2 = 0;
        bool stale = false; ///< the answer
    };
    static bool second_kick_owned(ParticleState& p, const DrumWalls& walls,
                                  std::span<const std::uint32_t> owned, double dt, double& kinetic,
                                  NextDrift* next = nullptr) noexcept;
    /// The test of NextDrift alone, on the current velocities and forces (after a force sample
    /// without a kick: the first one after a change of the state).
    static bool next_drift_stale(const ParticleState& p, std::span<const std::uint32_t> owned,
                                 double dt, const Vec3* x_build, double limit2) noexcept;
};

} // namespace drumbeat::sim
