#pragma once
/// @file rolling_friction.hpp
/// Rolling-friction torques (physics-spec §2.4), selected by schema::RollingModel. F_n is the
/// elastic normal force k_H δ^{3/2} (N, LIGGGHTS choice, physics-spec §8 item 7); torques in N·m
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
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/contact_properties.hpp"
#include "drumbeat/sim/vec3.hpp"

namespace drumbeat::sim {

struct RollingFriction {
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

} // namespace drumbeat::sim
