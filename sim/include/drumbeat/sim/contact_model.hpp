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
///
/// The law is written once, law<L>(), over a lane type L (contact_lane.hpp): ScalarLane for one
/// contact (evaluate(): the walls and the one-by-one pair loop, width 1) and SimdLane for one
/// lane of ContactBatch (contact_batch.hpp, width 8). It is branch-free: a contact that does not
/// touch computes zeros and ends with a zero history. Defined in this header and forced inline:
/// the compiler keeps the result in registers for the caller's follow-up.
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/contact_lane.hpp"
#include "drumbeat/sim/contact_properties.hpp"
#include "drumbeat/sim/hertz_normal.hpp"
#include "drumbeat/sim/mindlin_tangential.hpp"
#include "drumbeat/sim/rolling_friction.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <cmath>
#include <type_traits>

namespace drumbeat::sim {

template <class V>
struct BasicContactGeometry {
    V normal;           ///< unit, from body 1 towards body 2
    double overlap = 0; ///< m, δ_n; ≤ 0 means separated (an open contact then closes)
    double lever_1 = 0; ///< m, centre of body 1 to the contact point (R_1)
    double lever_2 = 0; ///< m, centre of body 2 to the contact point (R_2; wall 0)
    V velocity_1;       ///< m/s
    V omega_1;          ///< rad/s
    V velocity_2;       ///< m/s (a wall: its velocity at the contact point)
    V omega_2;          ///< rad/s
};

struct ContactGeometry : BasicContactGeometry<Vec3> {
    ContactGeometry() {
        normal = Vec3::UnitX();
        velocity_1 = omega_1 = velocity_2 = omega_2 = Vec3::Zero();
    }
};

/// Per-contact state carried from step to step; Flag is bool (ContactHistory) or, in a SIMD
/// lane, double 0 or 1.
template <class V, class Flag>
struct BasicContactHistory {
    V tangential{}; ///< ξ, m, accumulated tangential displacement
    // The previous force sample (all zero before first touch).
    V normal{};
    double fn_elastic = 0;        ///< N
    double fn_damping = 0;        ///< N
    V ft{};                       ///< N
    V roll_1{};                   ///< N·m
    V roll_2{};                   ///< N·m
    double energy_normal = 0;     ///< U_n, J
    double energy_tangential = 0; ///< U_t, J
    Flag active{};                ///< in contact at the previous sample
};

/// Aligned with the pair list / per-particle walls.
struct ContactHistory : BasicContactHistory<Vec3, bool> {
    ContactHistory() { tangential = normal = ft = roll_1 = roll_2 = Vec3::Zero(); }
};

/// A wall contact's history also keeps the previous torque on body 2 (the drum), which its
/// work_on_2 (the drive work) needs; particle pairs do without (160 bytes instead of 184).
struct WallContactHistory : ContactHistory {
    Vec3 torque_2 = Vec3::Zero(); ///< N·m, total torque on body 2
};

template <class V>
struct BasicContactForce {
    V force;                          ///< N, on body 2 (body 1 gets −force)
    V torque_1;                       ///< N·m, on body 1 (lever + rolling)
    V torque_2;                       ///< N·m, on body 2
    double normal_force = 0;          ///< N, total F_n (> 0 repulsive)
    double approach_speed = 0;        ///< m/s, −n̂·v_rel (> 0 approaching)
    double elastic_energy = 0;        ///< J, U_n + U_t after this step
    double dissipated_normal = 0;     ///< J over the step
    double dissipated_tangential = 0; ///< J over the step
    double dissipated_rolling = 0;    ///< J over the step
    double elastic_residual = 0;      ///< J over the step
    double work_on_2 = 0;             ///< J over the step
    bool in_contact = false;
    bool opened = false; ///< first touch at this call
    bool closed = false; ///< separated at this call (history has been reset)
    bool sliding = false;
};

struct ContactForce : BasicContactForce<Vec3> {
    ContactForce() { force = torque_1 = torque_2 = Vec3::Zero(); }
};

/// The rolling form a law<L>() instance evaluates (rolling_friction.hpp): projected covers
/// rvd, Ai type A and none.
enum class RollingForm { projected, constant_torque };

class ContactModel {
public:
    ContactModel() = default;
    ContactModel(schema::RollingModel rolling, bool clamp_tension)
        : m_rolling{rolling}, m_clamp_tension(clamp_tension) {}

    /// History = WallContactHistory also gives work_on_2; with ContactHistory work_on_2 is 0
    /// (the engine uses it for wall contacts only, as the drive work). Forces, torques and every
    /// other energy are the same either way.
    template <class History>
    [[nodiscard, gnu::always_inline]] ContactForce
    evaluate(const PairProperties& p, const ContactGeometry& g, History& history, double dt) const {
        static_assert(std::is_base_of_v<ContactHistory, History>);
        constexpr bool kWork2 = std::is_base_of_v<WallContactHistory, History>;
        const schema::RollingModel m = m_rolling.model;
        const bool roll_on = m != schema::RollingModel::none;
        const double sign = RollingFriction::spin_sign(m, p.wall);
        ContactForce out;
        if (m == schema::RollingModel::constant_torque) {
            law<ScalarLane, RollingForm::constant_torque, kWork2>(
                p, g, history, out, dt, {roll_on, sign, p.wall, m_clamp_tension});
        } else {
            law<ScalarLane, RollingForm::projected, kWork2>(
                p, g, history, out, dt, {roll_on, sign, p.wall, m_clamp_tension});
        }
        return out;
    }

    [[nodiscard]] schema::RollingModel rolling_model() const noexcept { return m_rolling.model; }
    [[nodiscard]] bool clamp_tension() const noexcept { return m_clamp_tension; }

    /// The choices of one law<L>() call, fixed for a batch.
    struct Switches {
        bool roll_on = true;    ///< rolling model ≠ none
        double spin_sign = 1.0; ///< RollingFriction::spin_sign
        bool wall = false;      ///< body 2 is the drum wall (constant torque's wall form)
        bool clamp_tension = false;
    };

    /// The law of one contact over lane type L. Props has PairProperties' k_hertz, cn_quarter,
    /// kt_root, ct_quarter, static_friction, rolling_friction and r_star; G is a
    /// BasicContactGeometry, H a BasicContactHistory (with torque_2 when kWork2), F a
    /// BasicContactForce, all of L's vector type.
    template <class L, RollingForm kForm, bool kWork2, class Props, class G, class H, class F>
    [[gnu::always_inline]] static void law(const Props& p, const G& g, H& h, F& out, double dt,
                                           Switches s);

private:
    RollingFriction m_rolling;
    bool m_clamp_tension = false;
};

template <class L, RollingForm kForm, bool kWork2, class Props, class G, class H, class F>
[[gnu::always_inline]] inline void ContactModel::law(const Props& p, const G& g, H& h, F& out,
                                                     double dt, Switches s) {
    using V = typename L::V;
    // Relative velocity of body 2's contact point, for a given normal (each force sample's work
    // uses the lever arms of its own geometry):
    //   v_2 − ω_2 × (R_2 n̂) − v_1 − ω_1 × (R_1 n̂) = (v_2 − v_1) − (R_1 ω_1 + R_2 ω_2) × n̂.
    const V dv = g.velocity_2 - g.velocity_1;
    const V spin_sum = L::weighted_sum(g.lever_1, g.omega_1, g.lever_2, g.omega_2);
    const V& n = g.normal;
    const V v_rel = dv - L::cross(spin_sum, n);
    const double v_n = L::dot(n, v_rel);
    const bool was_active = h.active != 0;

    // The Hertz–Mindlin coefficients from s = √δ and q = δ^{1/4} (contact_properties.hpp),
    // two square roots in all.
    const bool touching = g.overlap > 0.0;
    const double delta = touching ? g.overlap : 0.0;
    const double root = std::sqrt(delta);
    const double quarter = std::sqrt(root);
    const auto normal = HertzNormal::force(p.k_hertz, p.cn_quarter, delta, root, quarter, v_n,
                                           touching, s.clamp_tension);
    const double fn_el = normal.elastic;
    const double fn_d = normal.damping;
    const double fn = fn_el + fn_d;
    const V v_t = v_rel - v_n * n;
    const double s_t = p.kt_root * root;
    const auto tr = MindlinTangential::step<L>(p.static_friction, s_t, p.ct_quarter * quarter, n,
                                               v_t, std::abs(fn), touching, h.tangential, dt);
    const V& ft = tr.force;
    RollingFriction::TorquesOf<V> roll;
    if constexpr (kForm == RollingForm::constant_torque) {
        roll = RollingFriction::constant_torque<L>(s.wall, p.rolling_friction, g.lever_1, g.lever_2,
                                                   g.omega_1, g.omega_2, fn_el);
    } else {
        roll = RollingFriction::projected<L>(s.roll_on, s.spin_sign, p.rolling_friction, p.r_star,
                                             n, g.omega_1, g.omega_2, fn_el);
    }
    const double u_n = 0.4 * fn_el * delta; // (2/5) k_H δ^{5/2}
    const double u_t = 0.5 * s_t * L::norm2(tr.history);

    out.force = fn * n + ft;
    // Lever torques (R_1 n̂) × (−F_t) and (−R_2 n̂) × F_t: both −R_k (n̂ × F_t).
    const V n_cross_ft = L::cross(n, ft);
    out.torque_1 = roll.on_1 - g.lever_1 * n_cross_ft;
    out.torque_2 = roll.on_2 - g.lever_2 * n_cross_ft;
    out.normal_force = fn;
    out.approach_speed = -v_n;
    out.elastic_energy = u_n + u_t;
    out.in_contact = touching;
    out.opened = touching && !was_active;
    out.closed = !touching && was_active;
    out.sliding = tr.sliding;

    // Trapezoid work of the previous and the new sample over this step's displacement.
    const double half = 0.5 * dt;
    const V v_rel_prev = dv - L::cross(spin_sum, h.normal);
    const double vn_prev = L::dot(h.normal, v_rel_prev);
    const double w_el = half * (h.fn_elastic * vn_prev + fn_el * v_n);
    const double w_damp = half * (h.fn_damping * vn_prev + fn_d * v_n);
    const double w_t = half * (L::dot(h.ft, v_rel_prev) + L::dot(ft, v_rel));
    const double w_roll =
        half * (L::dot(h.roll_1 + roll.on_1, g.omega_1) + L::dot(h.roll_2 + roll.on_2, g.omega_2));
    if constexpr (kWork2) {
        const V force_prev = (h.fn_elastic + h.fn_damping) * h.normal + h.ft;
        out.work_on_2 = half * (L::dot(force_prev + out.force, g.velocity_2) +
                                L::dot(h.torque_2 + out.torque_2, g.omega_2));
    }
    out.dissipated_normal = -w_damp;
    out.dissipated_tangential = -w_t - (u_t - h.energy_tangential);
    out.dissipated_rolling = -w_roll;
    out.elastic_residual = w_el + (u_n - h.energy_normal);

    // The new sample (all zero once separated).
    const double on = touching ? 1.0 : 0.0;
    h.tangential = tr.history;
    h.normal = on * n;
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
    h.active =
        static_cast<decltype(h.active)>(on); // (a bool converted in a SIMD loop stays scalar)
}

} // namespace drumbeat::sim
