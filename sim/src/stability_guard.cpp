#include "drumbeat/sim/stability_guard.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <optional>

namespace drumbeat::sim {

void StabilityGuard::set_reference(const ParticleState& p, const Vec3& gravity, double diameter,
                                   double omega_target) {
    double mass = 0;
    double kinetic = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        mass += p.mass[i];
        kinetic +=
            0.5 * p.mass[i] * p.v[i].squaredNorm() + 0.5 / p.inv_inertia[i] * p.w[i].squaredNorm();
    }
    set_reference(mass, kinetic, gravity, diameter, omega_target);
}

void StabilityGuard::set_reference(double mass, double kinetic, const Vec3& gravity,
                                   double diameter, double omega_target) {
    const double shell = 0.5 * std::abs(omega_target) * diameter;
    const double reference = mass * (gravity.norm() * diameter + 0.5 * shell * shell) + kinetic;
    m_energy_limit = m_factor * std::max(reference, 1e-300);
}

void StabilityGuard::check(const ParticleState& p, double kinetic, const StepClock& clock) const {
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (const auto failure = test(p, i)) {
            fail_particle(*failure, p.id[i], p.x[i], clock);
        }
    }
    if (kinetic > m_energy_limit) {
        std::size_t fastest = 0;
        for (std::size_t i = 1; i < p.size(); ++i) {
            if (p.v[i].squaredNorm() > p.v[fastest].squaredNorm()) {
                fastest = i;
            }
        }
        const bool none = p.size() == 0;
        fail_runaway(kinetic, none ? -1 : static_cast<std::int64_t>(p.id[fastest]),
                     none ? 0.0 : p.v[fastest].norm(), clock);
    }
}

std::optional<StabilityFailure> StabilityGuard::test(const ParticleState& p, std::size_t i) const {
    if (!p.x[i].allFinite() || !p.v[i].allFinite() || !p.w[i].allFinite()) {
        return StabilityFailure::non_finite;
    }
    if (!m_walls.contains(p.x[i])) {
        return StabilityFailure::escaped;
    }
    return std::nullopt;
}

void StabilityGuard::fail_particle(StabilityFailure failure, std::uint32_t id, const Vec3& x,
                                   const StepClock& clock) const {
    if (failure == StabilityFailure::non_finite) {
        fail(StabilityFailure::non_finite, id,
             fmt::format("particle {} has a non-finite position or velocity", id),
             "lower /time/step_fraction (the integration diverged)", clock);
    }
    fail(StabilityFailure::escaped, id,
         fmt::format("particle {} at ({:.4g}, {:.4g}, {:.4g}) m left the drum", id, x.x(), x.y(),
                     x.z()),
         "lower /time/step_fraction or raise the stiffness; check explicit positions", clock);
}

void StabilityGuard::fail_runaway(double kinetic, std::int64_t fastest, double speed,
                                  const StepClock& clock) const {
    fail(StabilityFailure::runaway_energy, fastest,
         fmt::format("kinetic energy {:.4g} J exceeds the bound {:.4g} J (fastest particle {} "
                     "at {:.3g} m/s)",
                     kinetic, m_energy_limit, std::max<std::int64_t>(fastest, 0), speed),
         "lower /time/step_fraction (energy is being created by the integration)", clock);
}

void StabilityGuard::fail_overlap(schema::EventIds ids, double overlap, double r_min,
                                  const StepClock& clock) const {
    const bool wall = ids.second == schema::kWallId;
    const std::string bodies = wall ? fmt::format("particle {} with the drum wall", ids.first)
                                    : fmt::format("particles {} and {}", ids.first, ids.second);
    fail(StabilityFailure::overlap, ids.first,
         fmt::format("overlap of {} is {:.3g} m = {:.2f} % of {} (limit {:.2f} %)", bodies, overlap,
                     100.0 * overlap / r_min, wall ? "its radius" : "the smaller radius",
                     100.0 * m_overlap_limit),
         "raise the stiffness (/stiffness/shear_modulus) or lower /time/step_fraction", clock);
}

void StabilityGuard::fail(StabilityFailure failure, std::int64_t particle, const std::string& what,
                          const std::string& advice, const StepClock& clock) const {
    // A scene with an explicit time.step ignores time.step_fraction: name the key that acts.
    std::string hint = advice;
    if (m_explicit_step) {
        const std::string fraction = "/time/step_fraction";
        for (auto at = hint.find(fraction); at != std::string::npos; at = hint.find(fraction, at)) {
            hint.replace(at, fraction.size(), "/time/step (set explicitly in this scene)");
            at += fraction.size();
        }
    }
    throw StabilityError(
        failure, clock.time, clock.steps, particle,
        fmt::format("simulation unstable at t = {:.6g} s (step {}, dt = {:.4g} s): {}; {}",
                    clock.time, clock.steps, clock.dt, what, hint));
}

} // namespace drumbeat::sim
