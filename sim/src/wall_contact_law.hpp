#pragma once
// WallContactLaw: the contact law of contact_model.hpp for the wall contacts, as a scalar Vec3
// evaluation with branches (the equations, units and energy account of that header, and the
// docs/PHYSICS.md sections of hertz_normal.hpp, mindlin_tangential.hpp and rolling_friction.hpp).
//
// Why a second text of the law: ContactModel::law<ScalarLane> gives the same physics, but GCC
// vectorises (SLP) and contracts into FMA a branch-free scalar body differently from this
// branching one, so wall forces would change in the last bits, and a DEM run, being chaotic,
// would then diverge from the runs made so far. The pairs (ContactBatch, width 8) reproduce
// bit for bit through the shared law. To retire this file: call m_model.evaluate() in
// Simulation::process_wall (simulation_step.cpp) and accept the new rounding of the wall
// contacts (tests/sim/contact_model_test.cpp "the wall law agrees with the shared law" keeps the
// two within rounding meanwhile).
#include "drumbeat/sim/contact_model.hpp"

#include <cmath>

namespace drumbeat::sim {

struct WallTangential {
    struct Result {
        Vec3 force = Vec3::Zero(); ///< N, on the second body
        double stiffness = 0;      ///< S_t, N/m
        double slip = 0;           ///< m, |Δξ| removed by the Coulomb rescale this step
        bool sliding = false;
    };

    /// mindlin_tangential.hpp with S_t (N/m) and c_t (N·s/m) given.
    static Result update(double static_friction, double s_t, double c_t, const Vec3& normal,
                         const Vec3& v_t, double normal_force_abs, Vec3& history, double dt) {
        Result r;
        history -= history.dot(normal) * normal;
        history += v_t * dt;
        r.stiffness = s_t;
        const double limit = static_friction * normal_force_abs;
        if (limit <= 0.0) {
            r.slip = history.norm();
            history.setZero();
            r.sliding = true;
            return r;
        }
        const Vec3 spring = -r.stiffness * history;
        const double spring2 = spring.squaredNorm();
        if (spring2 > limit * limit) {
            // F = −S_t ξ·(limit/|S_t ξ|): the history shrinks by the same factor, ξ' = −F/S_t.
            const double shrink = limit / std::sqrt(spring2);
            r.force = spring * shrink;
            const Vec3 rescaled = history * shrink;
            r.slip = (history - rescaled).norm();
            history = rescaled;
            r.sliding = true;
            return r;
        }
        r.force = spring - c_t * v_t;
        return r;
    }
};

struct WallRolling {
    struct Torques {
        Vec3 on_1 = Vec3::Zero();
        Vec3 on_2 = Vec3::Zero();
    };

    schema::RollingModel model = schema::RollingModel::rvd;

    [[nodiscard, gnu::always_inline]] Torques torques(const PairProperties& p, const Vec3& normal,
                                                      double lever_1, double lever_2,
                                                      const Vec3& omega_1, const Vec3& omega_2,
                                                      double elastic_normal_force) const {
        Torques t;
        const double scale = p.rolling_friction * elastic_normal_force;
        if (model == schema::RollingModel::none || scale <= 0.0) {
            return t;
        }
        const auto unit = [](const Vec3& v) -> Vec3 {
            const double n = v.norm();
            return n > 0.0 ? Vec3(v * (1.0 / n)) : Vec3(Vec3::Zero());
        };
        const auto perp = [&normal](const Vec3& v) -> Vec3 { return v - v.dot(normal) * normal; };
        switch (model) {
        case schema::RollingModel::rvd: {
            const Vec3 spin = p.wall ? Vec3(omega_1 - omega_2) : Vec3(0.5 * (omega_1 + omega_2));
            t.on_1 = -scale * p.r_star * unit(perp(spin));
            t.on_2 = p.wall ? Vec3(-t.on_1) : t.on_1;
            break;
        }
        case schema::RollingModel::constant_torque:
            if (p.wall) {
                t.on_1 = -scale * lever_1 * unit(omega_1 - omega_2);
                t.on_2 = -t.on_1;
            } else {
                t.on_1 = -scale * lever_1 * unit(omega_1);
                t.on_2 = -scale * lever_2 * unit(omega_2);
            }
            break;
        case schema::RollingModel::ai_type_a:
            t.on_1 = -scale * p.r_star * unit(perp(omega_1 - omega_2));
            t.on_2 = -t.on_1;
            break;
        case schema::RollingModel::none:
            break;
        }
        return t;
    }
};

class WallContactLaw {
public:
    WallContactLaw(schema::RollingModel rolling, bool clamp_tension)
        : m_rolling{rolling}, m_clamp_tension(clamp_tension) {}

    /// ContactModel::evaluate for a wall contact (WallContactHistory: work_on_2 is the drive
    /// work).
    template <class History>
    [[nodiscard]] ContactForce evaluate(const PairProperties& p, const ContactGeometry& g,
                                        History& history, double dt) const;

private:
    WallRolling m_rolling;
    bool m_clamp_tension = false;
};

template <class History>
[[gnu::always_inline]] inline ContactForce WallContactLaw::evaluate(const PairProperties& p,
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
    WallRolling::Torques roll;
    double u_n = 0;
    double u_t = 0;
    const bool touching = g.overlap > 0.0;
    if (touching) {
        // The Hertz–Mindlin coefficients from s = √δ and q = δ^{1/4} (contact_properties.hpp);
        // the same formulas as HertzNormal and WallTangential, two square roots in all.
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
            WallTangential::update(p.static_friction, p.kt_root * root, p.ct_quarter * quarter, n,
                                   v_t, std::abs(fn), h.tangential, dt);
        ft = tr.force;
        out.sliding = tr.sliding;

        roll = m_rolling.torques(p, n, g.lever_1, g.lever_2, g.omega_1, g.omega_2, fn_el);
        u_n = 0.4 * fn_el * delta; // (2/5) k_H δ^{5/2}
        u_t = 0.5 * tr.stiffness * h.tangential.squaredNorm();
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
