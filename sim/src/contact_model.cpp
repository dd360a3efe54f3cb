#include "drumbeat/sim/contact_model.hpp"

#include "drumbeat/sim/hertz_normal.hpp"
#include "drumbeat/sim/mindlin_tangential.hpp"

#include <cmath>

namespace drumbeat::sim {

ContactForce ContactModel::evaluate(const PairProperties& p, const ContactGeometry& g,
                                    ContactHistory& h, double dt) const {
    ContactForce out;
    // Relative velocity of body 2's contact point, for a given normal (each force sample's work
    // uses the lever arms of its own geometry).
    const auto v_rel_at = [&g](const Vec3& n) -> Vec3 {
        return g.velocity_2 - g.omega_2.cross(g.lever_2 * n) - g.velocity_1 -
               g.omega_1.cross(g.lever_1 * n);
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
        const double delta = g.overlap;
        fn_el = HertzNormal::elastic_force(p, delta);
        fn_d = -HertzNormal::damping_coefficient(p, delta) * v_n;
        if (m_clamp_tension && fn_el + fn_d < 0.0) {
            fn_d = -fn_el;
        }
        const double fn = fn_el + fn_d;
        const Vec3 v_t = v_rel - v_n * n;
        const auto tr = MindlinTangential::update(p, delta, n, v_t, std::abs(fn), h.tangential, dt);
        ft = tr.force;
        out.sliding = tr.sliding;
        out.coulomb_slip = p.static_friction * std::abs(fn) * tr.slip;
        roll = m_rolling.torques(p, n, g.lever_1, g.lever_2, g.omega_1, g.omega_2, fn_el);
        u_n = HertzNormal::elastic_energy(p, delta);
        u_t = MindlinTangential::elastic_energy(tr.stiffness, h.tangential);
        out.normal_force = fn;
    }
    out.force = (fn_el + fn_d) * n + ft;
    out.torque_1 = (g.lever_1 * n).cross(-ft) + roll.on_1;
    out.torque_2 = (-g.lever_2 * n).cross(ft) + roll.on_2;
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
    const Vec3 force_prev = (h.fn_elastic + h.fn_damping) * h.normal + h.ft;
    out.work_on_2 = half * ((force_prev + out.force).dot(g.velocity_2) +
                            (h.torque_2 + out.torque_2).dot(g.omega_2));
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
        h.torque_2 = out.torque_2;
        h.energy_normal = u_n;
        h.energy_tangential = u_t;
        h.active = true;
    } else {
        h = ContactHistory{};
    }
    return out;
}

} // namespace drumbeat::sim
