#pragma once
/// @file stability_guard.hpp
/// StabilityGuard: the checks that stop a run that went wrong (StabilityError): a non-finite
/// position or velocity, a particle centre outside the drum, an overlap above overlap_limit ×
/// the smaller radius, and kinetic energy above kinetic_energy_factor × E_ref with
///   E_ref = M (|g| D + ½ (ω D/2)²) + the kinetic energy when the reference was set
/// (M the total mass, D the drum diameter, ω the drum speed after spin-up). Every message names
/// the time, the step, the particle and the scene key to change.
#include "drumbeat/schema/collision_event.hpp"
#include "drumbeat/sim/drum_walls.hpp"
#include "drumbeat/sim/particle_state.hpp"
#include "drumbeat/sim/stability_error.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace drumbeat::sim {

class SimulationCheckpoint;

/// Where a run stands, for the messages.
struct StepClock {
    double time = 0; ///< s
    std::uint64_t steps = 0;
    double dt = 0; ///< s
};

class StabilityGuard {
public:
    friend class SimulationCheckpoint; ///< saves and restores the state (simulation_checkpoint.hpp)
    StabilityGuard() = default;
    /// explicit_step: the scene sets time.step (the advice then names it, not step_fraction).
    StabilityGuard(double overlap_limit, double kinetic_energy_factor, bool explicit_step,
                   const DrumWalls& walls)
        : m_overlap_limit(overlap_limit), m_factor(kinetic_energy_factor),
          m_explicit_step(explicit_step), m_walls(walls) {}

    [[nodiscard]] double overlap_limit() const noexcept { return m_overlap_limit; }
    /// J, the kinetic-energy bound: kinetic_energy_factor × E_ref.
    [[nodiscard]] double energy_limit() const noexcept { return m_energy_limit; }
    /// E_ref from the particles' masses and motion now, |gravity| (m/s²), the drum diameter
    /// (m) and its speed after spin-up (rad/s).
    void set_reference(const ParticleState& p, const Vec3& gravity, double diameter,
                       double omega_target);
    /// The same from the sums: M (kg) and the kinetic energy now (J) (a decomposed run adds
    /// the ranks' shares first).
    void set_reference(double mass, double kinetic, const Vec3& gravity, double diameter,
                       double omega_target);

    /// Every particle finite and inside the drum, and kinetic (J, the total) within the bound.
    /// Throws for the first particle (by index) that test() fails, then for kinetic above the
    /// bound (naming the fastest particle, the first by index of the largest |v|).
    void check(const ParticleState& p, double kinetic, const StepClock& clock) const;
    /// Which test particle i fails: non_finite (x, v or ω), else escaped (its centre outside
    /// the drum); none.
    [[nodiscard]] std::optional<StabilityFailure> test(const ParticleState& p, std::size_t i) const;
    /// check()'s message for particle `id` that failed test() (`x`: its position, named when it
    /// escaped).
    [[noreturn]] void fail_particle(StabilityFailure failure, std::uint32_t id, const Vec3& x,
                                    const StepClock& clock) const;
    /// check()'s message for kinetic (J) above the bound: the fastest particle's id (−1: none)
    /// and speed (m/s).
    [[noreturn]] void fail_runaway(double kinetic, std::int64_t fastest, double speed,
                                   const StepClock& clock) const;
    [[noreturn]] void fail_overlap(schema::EventIds ids, double overlap, double r_min,
                                   const StepClock& clock) const;
    [[noreturn]] void fail(StabilityFailure failure, std::int64_t particle, const std::string& what,
                           const std::string& advice, const StepClock& clock) const;

private:
    double m_overlap_limit = 0.05;
    double m_factor = 10.0;
    bool m_explicit_step = false;
    DrumWalls m_walls;
    double m_energy_limit = 0;
};

} // namespace drumbeat::sim
