#pragma once
/// @file mindlin_tangential.hpp
/// Mindlin "no-slip" tangential spring with damping and a Coulomb cap (docs/PHYSICS.md §2.3),
/// LIGGGHTS behaviour (docs/PHYSICS.md §8 item 6):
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
///
/// step<L>() is the form the contact law evaluates (contact_model.hpp) over a lane type L
/// (contact_lane.hpp), branch-free; update() is the same for one Vec3 contact.
#include "drumbeat/sim/contact_lane.hpp"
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

    template <class L>
    struct Step {
        typename L::V force;     ///< F_t, N, on the second body
        typename L::V history;   ///< ξ after the step (0 when not touching or without grip)
        typename L::V displaced; ///< ξ re-projected and advanced, before the Coulomb rescale
        bool sliding = false;    ///< touching and capped (or no grip: μ_s|F_n| = 0)
    };

    /// One step of a contact, touching or not, with S_t and c_t given (from one δ^{1/4},
    /// contact_properties.hpp).
    template <class L>
    [[nodiscard, gnu::always_inline]] static Step<L>
    step(double static_friction, double s_t, double c_t, const typename L::V& normal,
         const typename L::V& v_t, double normal_force_abs, bool touching,
         const typename L::V& history, double dt) {
        using V = typename L::V;
        V x = history;
        x -= L::dot(x, normal) * normal;
        x += v_t * dt;
        const double limit = static_friction * normal_force_abs;
        const V spring = -s_t * x;
        const double spring2 = L::norm2(spring);
        const bool no_grip = !(limit > 0.0) | !touching;
        const bool slide = spring2 > limit * limit;
        // F = −S_t ξ·(limit/|S_t ξ|): the history shrinks by the same factor, ξ' = −F/S_t.
        const double capped = limit / std::sqrt(slide ? spring2 : 1.0);
        const double shrink = slide ? capped : 1.0;
        const double keep = no_grip ? 0.0 : shrink;
        const V stick = spring - c_t * v_t;
        const V slip = spring * shrink;
        Step<L> r;
        r.force = L::select(no_grip, L::zero(), L::select(slide, slip, stick));
        r.history = x * keep;
        r.displaced = x;
        r.sliding = touching & (no_grip | slide);
        return r;
    }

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
        const auto s = step<ScalarLane>(static_friction, s_t, c_t, normal, v_t, normal_force_abs,
                                        true, history, dt);
        Result r;
        r.force = s.force;
        r.stiffness = s_t;
        r.slip = s.sliding ? (s.displaced - s.history).norm() : 0.0;
        r.sliding = s.sliding;
        history = s.history;
        return r;
    }

    [[nodiscard]] static double elastic_energy(double stiffness_t, const Vec3& history) {
        return 0.5 * stiffness_t * history.squaredNorm();
    }
};

} // namespace drumbeat::sim
