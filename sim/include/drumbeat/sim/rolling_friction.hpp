#pragma once
/// @file rolling_friction.hpp
/// Rolling-friction torques (docs/PHYSICS.md §2.4), selected by schema::RollingModel. F_n is the
/// elastic normal force k_H δ^{3/2} (N, LIGGGHTS choice, docs/PHYSICS.md §8 item 7); torques in N·m
/// about each body's centre; ω in rad/s. x̂ = x/|x| (no torque when x = 0); (·)_⊥ = component
/// perpendicular to n̂.
///
///   rvd (EDEM relative-velocity dependent, as documented, τ_2 = τ_1):
///       particles: Ω = ½(ω_1 + ω_2);  wall: Ω = ω_1 − ω_wall
///       τ_1 = −μ_r F_n R* Ω̂_⊥         (n̂ × v_t/|v_t| with v_t = Ω × r equals Ω̂_⊥)
///       τ_2 = τ_1 (particles), −τ_1 (wall: the reaction on the drum)
///   constant_torque (EDEM standard "directional constant torque"):
///       particles: τ_k = −μ_r F_n R_k ω̂_k (each body's own spin; R_k = centre-to-contact lever)
///       wall: τ_1 = −μ_r F_n R_1 (ω_1 − ω_wall)^, τ_2 = −τ_1
///   ai_type_a (Ai et al. 2011 type A, LIGGGHTS `cdt`):
///       ω_r = (ω_1 − ω_2)_⊥,  τ_1 = −μ_r F_n R* ω̂_r,  τ_2 = −τ_1
///   none: no torque.
/// For a wall the spin is taken relative to the drum's rigid rotation ω_wall, so a particle
/// co-rotating with the drum feels none (for a resting drum this is the documented form).
/// Each variant's power τ_1·ω_1 + τ_2·ω_2 is ≤ 0 for the instantaneous velocities.
///
/// The contact law (contact_model.hpp) evaluates two forms over a lane type L (contact_lane.hpp):
///   projected<L>        τ_1 = −μ_r F_n R* (ω_1 + sign ω_2)^_⊥, τ_2 = sign τ_1: rvd between
///                       particles is sign = +1 (only Ω̂ enters, so ½ is left out), rvd at a
///                       wall and Ai type A are sign = −1;
///                       on = false gives none
///   constant_torque<L>  the EDEM standard form above.
/// torques() is the same for one Vec3 contact, by model.
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/contact_lane.hpp"
#include "drumbeat/sim/contact_properties.hpp"
#include "drumbeat/sim/vec3.hpp"

namespace drumbeat::sim {

struct RollingFriction {
    template <class V>
    struct TorquesOf {
        V on_1; ///< N·m, about body 1's centre
        V on_2; ///< N·m, about body 2's centre
    };
    using Torques = TorquesOf<Vec3>;

    schema::RollingModel model = schema::RollingModel::rvd;

    /// The spin sign of projected() for this model and a pair (wall: the second body a wall).
    [[nodiscard]] static double spin_sign(schema::RollingModel m, bool wall) noexcept {
        return wall || m == schema::RollingModel::ai_type_a ? -1.0 : 1.0;
    }

    template <class L>
    [[nodiscard, gnu::always_inline]] static TorquesOf<typename L::V>
    projected(bool on, double sign, double rolling_friction, double r_star,
              const typename L::V& normal, const typename L::V& omega_1,
              const typename L::V& omega_2, double elastic_normal_force) {
        using V = typename L::V;
        const V spin = omega_1 + sign * omega_2;
        const V perp = spin - L::dot(spin, normal) * normal;
        const double scale = rolling_friction * elastic_normal_force;
        TorquesOf<V> t;
        t.on_1 = L::scaled_unit(on & (scale > 0.0), -scale * r_star, perp);
        t.on_2 = sign * t.on_1;
        return t;
    }

    template <class L>
    [[nodiscard, gnu::always_inline]] static TorquesOf<typename L::V>
    constant_torque(bool wall, double rolling_friction, double lever_1, double lever_2,
                    const typename L::V& omega_1, const typename L::V& omega_2,
                    double elastic_normal_force) {
        using V = typename L::V;
        const double scale = rolling_friction * elastic_normal_force;
        const bool on = scale > 0.0;
        TorquesOf<V> t;
        t.on_1 = L::scaled_unit(on, -scale * lever_1, L::select(wall, omega_1 - omega_2, omega_1));
        const V own_2 = L::scaled_unit(on & !wall, -scale * lever_2, omega_2);
        t.on_2 = L::select(wall, -t.on_1, own_2);
        return t;
    }

    [[nodiscard]] Torques torques(const PairProperties& p, const Vec3& normal, double lever_1,
                                  double lever_2, const Vec3& omega_1, const Vec3& omega_2,
                                  double elastic_normal_force) const {
        if (model == schema::RollingModel::constant_torque) {
            return constant_torque<ScalarLane>(p.wall, p.rolling_friction, lever_1, lever_2,
                                               omega_1, omega_2, elastic_normal_force);
        }
        return projected<ScalarLane>(model != schema::RollingModel::none, spin_sign(model, p.wall),
                                     p.rolling_friction, p.r_star, normal, omega_1, omega_2,
                                     elastic_normal_force);
    }
};

} // namespace drumbeat::sim
