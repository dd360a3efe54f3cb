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
/// evaluate() is defined in this header and forced inline (GCC 12 kept it out of line even
/// here: 46 % of the profile behind one call per touching pair per step).
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/contact_properties.hpp"
#include "drumbeat/sim/mindlin_tangential.hpp"
#include "drumbeat/sim/rolling_friction.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <cmath>
#include <type_traits>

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
    double energy_normal = 0;     ///< U_n, J
    double energy_tangential = 0; ///< U_t, J
    bool active = false;          ///< in contact at the previous sample
};

/// A wall contact's history also keeps the previous torque on body 2 (the drum), which its
/// work_on_2 (the drive work) needs; particle pairs do without (160 bytes instead of 184).
struct WallContactHistory : ContactHistory {
    Vec3 torque_2 = Vec3::Zero(); ///< N·m, total torque on body 2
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

    /// History = WallContactHistory also gives work_on_2; with ContactHistory work_on_2 is 0
    /// (the engine uses it for wall contacts only, as the drive work). Forces, torques and every
    /// other energy are the same either way.
    template <class History>
    [[nodiscard]] ContactForce evaluate(const PairProperties& p, const ContactGeometry& g,
                                        History& history, double dt) const;

    [[nodiscard]] schema::RollingModel rolling_model() const noexcept { return m_rolling.model; }
    [[nodiscard]] bool clamp_tension() const noexcept { return m_clamp_tension; }

private:
    RollingFriction m_rolling;
    bool m_clamp_tension = false;
};

template <class History>
[[gnu::always_inline]] inline ContactForce ContactModel::evaluate(const PairProperties& p,
                                                                  const ContactGeometry& g,
                                                                  History& h, double dt) const {
    static_assert(std::is_base_of_v<ContactHistory, History>);
    constexpr bool kWork2 = std::is_base_of_v<WallContactHistory, History>;
    ContactForce out;
    // Relative velocity of body 2's contact point, for a given normal (each force sample's work
    // uses the lever arms of its own geometry):
    //   v_2 − ω_2 × (R_2 n̂) − v_1 − ω_1 × (R_1 n̂) = (v_2 − v_1) − (R_1 ω_1 + R_2 ω_2) × n̂.
    const Vec3 dv = g.velocity_2 - g.velocity_1;
    const Vec3 spin_sum = g.lever_1 * g.omega_1 + g.lever_2 * g.omega_2;
    const auto v_rel_at = [&dv, &spin_sum](const Vec3& n) -> Vec3 {
        return dv - spin_sum.cross(n);
    };
    const Vec3& n = g.normal;
    const Vec3 v_rel = v_rel_at(n);
    const double v_n = n.dot(v_rel);
    out.approach_speed = -v_n;

    double fn_el = 0;
    double fn_d = 0;
    Vec3 ft = Vec3::Zero();
    RollingFriction::Torques roll;
    double u_n = 0;
    double u_t = 0;
    const bool touching = g.overlap > 0.0;
    if (touching) {
        // The Hertz–Mindlin coefficients from s = √δ and q = δ^{1/4} (contact_properties.hpp);
        // the same formulas as HertzNormal and MindlinTangential, two square roots in all.
        const double delta = g.overlap;
        const double root = std::sqrt(delta);
        const double quarter = std::sqrt(root);
        fn_el = p.k_hertz * delta * root;
        fn_d = -(p.cn_quarter * quarter) * v_n;
        if (m_clamp_tension && fn_el + fn_d < 0.0) {
            fn_d = -fn_el;
        }
        const double fn = fn_el + fn_d;
        const Vec3 v_t = v_rel - v_n * n;
        const auto tr =
            MindlinTangential::update(p.static_friction, p.kt_root * root, p.ct_quarter * quarter,
                                      n, v_t, std::abs(fn), h.tangential, dt);
        ft = tr.force;
        out.sliding = tr.sliding;
        out.coulomb_slip = p.static_friction * std::abs(fn) * tr.slip;
        roll = m_rolling.torques(p, n, g.lever_1, g.lever_2, g.omega_1, g.omega_2, fn_el);
        u_n = 0.4 * fn_el * delta; // (2/5) k_H δ^{5/2}
        u_t = MindlinTangential::elastic_energy(tr.stiffness, h.tangential);
        out.normal_force = fn;
    }
    out.force = (fn_el + fn_d) * n + ft;
    // Lever torques (R_1 n̂) × (−F_t) and (−R_2 n̂) × F_t: both −R_k (n̂ × F_t).
    const Vec3 n_cross_ft = n.cross(ft);
    out.torque_1 = roll.on_1 - g.lever_1 * n_cross_ft;
    out.torque_2 = roll.on_2 - g.lever_2 * n_cross_ft;
    out.elastic_energy = u_n + u_t;
    out.in_contact = touching;
    out.opened = touching && !h.active;
    out.closed = !touching && h.active;

    // Trapezoid work of the previous and the new sample over this step's displacement.
    const double half = 0.5 * dt;
    const Vec3 v_rel_prev = v_rel_at(h.normal);
    const double vn_prev = h.normal.dot(v_rel_prev);
    const double w_el = half * (h.fn_elastic * vn_prev + fn_el * v_n);
    const double w_damp = half * (h.fn_damping * vn_prev + fn_d * v_n);
    const double w_t = half * (h.ft.dot(v_rel_prev) + ft.dot(v_rel));
    const double w_roll =
        half * ((h.roll_1 + roll.on_1).dot(g.omega_1) + (h.roll_2 + roll.on_2).dot(g.omega_2));
    if constexpr (kWork2) {
        const Vec3 force_prev = (h.fn_elastic + h.fn_damping) * h.normal + h.ft;
        out.work_on_2 = half * ((force_prev + out.force).dot(g.velocity_2) +
                                (h.torque_2 + out.torque_2).dot(g.omega_2));
    }
    out.dissipated_normal = -w_damp;
    out.dissipated_tangential = -w_t - (u_t - h.energy_tangential);
    out.dissipated_rolling = -w_roll;
    out.elastic_residual = w_el + (u_n - h.energy_normal);

    if (touching) {
        h.normal = n;
        h.fn_elastic = fn_el;
        h.fn_damping = fn_d;
        h.ft = ft;
        h.roll_1 = roll.on_1;
        h.roll_2 = roll.on_2;
        if constexpr (kWork2) {
            h.torque_2 = out.torque_2;
        }
        h.energy_normal = u_n;
        h.energy_tangential = u_t;
        h.active = true;
    } else {
        h = History{};
    }
    return out;
}

} // namespace drumbeat::sim
