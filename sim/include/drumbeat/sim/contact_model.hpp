#pragma once
/// @file contact_model.hpp
/// One contact, one step: Hertz normal + Mindlin tangential + rolling friction (hertz_normal.hpp,
/// mindlin_tangential.hpp, rolling_friction.hpp) with the exact per-step energy account.
///
/// Conventions: body 1 is particle i (or the particle of a wall contact), body 2 is particle j
/// (or the wall). n̂ points from body 1 to body 2; `force` acts on body 2 and −force on body 1.
/// The contact-point velocity of body k is v_k + ω_k × (±lever_k n̂) (lever_1 along +n̂, lever_2
/// along −n̂); a wall passes its velocity at the contact point as velocity_2, its angular
/// velocity as omega_2 and lever_2 = 0. The integrator (velocity Verlet) passes the half-step
/// velocities v_{n+1/2}, ω_{n+1/2}: over the step that just ended every body moved by exactly
/// v dt and turned by ω dt.
///
/// Energy account (J, over the step that ended at this call). Velocity Verlet applies each force
/// sample F_k in the half-kick before and after it, so the kinetic energy change over a step is
/// exactly the trapezoid ½(W(F_n) + W(F_{n+1})) of the two samples' work over the step's
/// displacement (up to a telescoping term F²Δt²/8m that vanishes between contact-free states).
/// The model stores the previous sample and returns, for each mechanism, that trapezoid work:
///   dissipated_normal     = −work of the normal damping force F_n^d n̂
///   dissipated_tangential = −work of F_t − ΔU_t (U_t = ½S_tξ²; includes damping, Coulomb slip,
///                           history re-projection and the work of S_t changing with δ)
///   dissipated_rolling    = −work of the rolling torques (relative to the wall's rotation)
///   elastic_residual      = work of F_n^e + ΔU_n: the time-discretisation error of the
///                           conservative part (the only term that keeps a ledger from closing
///                           to rounding; O(Δt²), 0 for Δt → 0)
///   work_on_2             = work done on body 2 at its contact point (a wall: −drive work)
/// so that  (work on body 1) + work_on_2 = −ΔU_n − ΔU_t − Σ dissipated + elastic_residual, and
/// the run's ledger closes as  drive = Δ(kinetic + rotational + gravitational + elastic)
/// + Σ dissipated − Σ elastic_residual  exactly (to rounding).
/// With dt = 0 the call only initialises the force sample (no displacement, no work).
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/contact_properties.hpp"
#include "drumbeat/sim/rolling_friction.hpp"
#include "drumbeat/sim/vec3.hpp"

namespace drumbeat::sim {

struct ContactGeometry {
    Vec3 normal = Vec3::UnitX(); ///< unit, from body 1 towards body 2
    double overlap = 0;          ///< m, δ_n; ≤ 0 means separated (an open contact then closes)
    double lever_1 = 0;          ///< m, centre of body 1 to the contact point (R_1)
    double lever_2 = 0;          ///< m, centre of body 2 to the contact point (R_2; wall 0)
    Vec3 velocity_1 = Vec3::Zero();
    Vec3 omega_1 = Vec3::Zero();
    Vec3 velocity_2 = Vec3::Zero();
    Vec3 omega_2 = Vec3::Zero();
};

/// Per-contact state carried from step to step (aligned with the pair list / per-particle walls).
struct ContactHistory {
    Vec3 tangential = Vec3::Zero(); ///< ξ, m, accumulated tangential displacement
    // The previous force sample (all zero before first touch).
    Vec3 normal = Vec3::Zero();
    double fn_elastic = 0;        ///< N
    double fn_damping = 0;        ///< N
    Vec3 ft = Vec3::Zero();       ///< N
    Vec3 roll_1 = Vec3::Zero();   ///< N·m
    Vec3 roll_2 = Vec3::Zero();   ///< N·m
    Vec3 torque_2 = Vec3::Zero(); ///< N·m, total torque on body 2
    double energy_normal = 0;     ///< U_n, J
    double energy_tangential = 0; ///< U_t, J
    bool active = false;          ///< in contact at the previous sample
};

struct ContactForce {
    Vec3 force = Vec3::Zero();        ///< N, on body 2 (body 1 gets −force)
    Vec3 torque_1 = Vec3::Zero();     ///< N·m, on body 1 (lever + rolling)
    Vec3 torque_2 = Vec3::Zero();     ///< N·m, on body 2
    double normal_force = 0;          ///< N, total F_n (> 0 repulsive)
    double approach_speed = 0;        ///< m/s, −n̂·v_rel (> 0 approaching)
    double elastic_energy = 0;        ///< J, U_n + U_t after this step
    double dissipated_normal = 0;     ///< J over the step
    double dissipated_tangential = 0; ///< J over the step
    double dissipated_rolling = 0;    ///< J over the step
    double coulomb_slip = 0;          ///< J, μ_s|F_n||Δξ_slip| (diagnostic, part of tangential)
    double elastic_residual = 0;      ///< J over the step
    double work_on_2 = 0;             ///< J over the step
    bool in_contact = false;
    bool opened = false; ///< first touch at this call
    bool closed = false; ///< separated at this call (history has been reset)
    bool sliding = false;
};

class ContactModel {
public:
    ContactModel() = default;
    ContactModel(schema::RollingModel rolling, bool clamp_tension)
        : m_rolling{rolling}, m_clamp_tension(clamp_tension) {}

    [[nodiscard]] ContactForce evaluate(const PairProperties& p, const ContactGeometry& g,
                                        ContactHistory& history, double dt) const;

    [[nodiscard]] schema::RollingModel rolling_model() const noexcept { return m_rolling.model; }
    [[nodiscard]] bool clamp_tension() const noexcept { return m_clamp_tension; }

private:
    RollingFriction m_rolling;
    bool m_clamp_tension = false;
};

} // namespace drumbeat::sim
