#pragma once
/// @file mindlin_tangential.hpp
/// Mindlin "no-slip" tangential spring with damping and a Coulomb cap (physics-spec §2.3),
/// LIGGGHTS behaviour (physics-spec §8 item 6):
///
///   history            ξ ← ξ − (ξ·n̂) n̂  (re-project onto the current tangent plane), ξ += v_t Δt m
///   stiffness          S_t = 8 G* √(R* δ)                                             N/m
///   spring             F_t^s = −S_t ξ                                                 N
///   damping            F_t^d = −c_t v_t,  c_t = −2 √(5/6) β √(S_t m*)                  N
///   Coulomb test       |F_t^s| > μ_s |F_n|  (spring part only) → sliding:
///                      F_t = μ_s|F_n| F_t^s/|F_t^s|, ξ ← −F_t/S_t (history rescaled), no damping
///   otherwise          F_t = F_t^s + F_t^d (sticking; may exceed μ_s|F_n| by the damping part)
///   stored energy      U_t = ½ S_t |ξ|²                                                J
///   slip work          μ_s |F_n| |Δξ_slip| (diagnostic; the exact tangential dissipation is the
///                      work of F_t minus ΔU_t, see contact_model.hpp)
/// v_t (m/s) is the tangential velocity of the second body's contact point relative to the
/// first's; F_t acts on the second body (the first gets −F_t). μ_s = 0 gives F_t = 0.
#include "drumbeat/sim/contact_properties.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <cmath>

namespace drumbeat::sim {

struct MindlinTangential {
    struct Result {
        Vec3 force = Vec3::Zero(); ///< N, on the second body
        double stiffness = 0;      ///< S_t, N/m
        double slip = 0;           ///< m, |Δξ| removed by the Coulomb rescale this step
        bool sliding = false;
    };

    [[nodiscard]] static double stiffness(const PairProperties& p, double overlap) {
        return 8.0 * p.g_star * std::sqrt(p.r_star * overlap);
    }

    /// Advances the history ξ by one step and returns the tangential force.
    static Result update(const PairProperties& p, double overlap, const Vec3& normal,
                         const Vec3& v_t, double normal_force_abs, Vec3& history, double dt) {
        constexpr double two_sqrt_5_6 = 1.8257418583505538;
        const double s_t = stiffness(p, overlap);
        const double c_t = -two_sqrt_5_6 * p.beta * std::sqrt(s_t * p.m_star);
        return update(p.static_friction, s_t, c_t, normal, v_t, normal_force_abs, history, dt);
    }

    /// The same with the stiffness S_t (N/m) and damping coefficient c_t (N·s/m) given (the
    /// contact model derives both from one δ^{1/4}, contact_properties.hpp).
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

    [[nodiscard]] static double elastic_energy(double stiffness_t, const Vec3& history) {
        return 0.5 * stiffness_t * history.squaredNorm();
    }
};

} // namespace drumbeat::sim
