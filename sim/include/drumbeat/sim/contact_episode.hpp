#pragma once
/// @file contact_episode.hpp
/// Per-contact energy bookkeeping from first touch to separation (docs/DESIGN.md §5,
/// docs/PHYSICS.md §4), turned into schema::CollisionEvent records: `closed` at separation,
/// `segment` every segment interval while the contact stays open.
///
/// Energies (J) are the contact model's exact per-step dissipation (contact_model.hpp), summed
/// in double and converted to float only in the event. The event position is the mean contact
/// point weighted by each step's |dissipated energy| (m, lab frame); the contact point of a step
/// is the middle of the overlap, x_1 + (R_1 − δ/2) n̂. Its error against the exact
/// energy-weighted point is bounded by the distance the contact point travels during one step
/// (|v| Δt, ~1e-5 m) since per-step weights are exact; when no energy was dissipated the last
/// contact point is used. impact_speed (m/s) is the normal approach speed at first touch, given
/// to the first event of the episode only (0 for later segments and for their closing event);
/// a first touch whose normal velocity already recedes (a grazing touch found after the drift)
/// has impact speed 0, not its small negative approach speed.
#include "drumbeat/schema/collision_event.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace drumbeat::sim {

struct ContactEpisode {
    double segment_start = 0; ///< s
    double energy_normal = 0; ///< J, since segment_start
    double energy_tangential = 0;
    double energy_rolling = 0;
    Vec3 weighted_point = Vec3::Zero(); ///< Σ |ΔE| x, J·m
    double weight = 0;                  ///< Σ |ΔE|, J
    float impact_speed = 0;
    bool impact_pending = false;

    void begin(double time, double approach_speed) {
        *this = ContactEpisode{};
        segment_start = time;
        impact_speed = static_cast<float>(std::max(approach_speed, 0.0));
        impact_pending = true;
    }

    void add(double normal, double tangential, double rolling, const Vec3& point) {
        energy_normal += normal;
        energy_tangential += tangential;
        energy_rolling += rolling;
        const double w = std::abs(normal) + std::abs(tangential) + std::abs(rolling);
        weighted_point += w * point;
        weight += w;
    }

    [[nodiscard]] double energy() const noexcept {
        return energy_normal + energy_tangential + energy_rolling;
    }

    /// The event of the segment or episode that ends at `time`, whose contact point at that
    /// step is `point` (the event's position when no energy was dissipated); resets the sums.
    [[nodiscard]] schema::CollisionEvent take_event(double time, schema::EventKind kind,
                                                    std::uint8_t pair, const Vec3& point) {
        schema::CollisionEvent e{};
        e.time = time;
        const Vec3 x = weight > 0.0 ? Vec3(weighted_point / weight) : point;
        for (int k = 0; k < 3; ++k) {
            e.position[k] = static_cast<float>(x[k]);
        }
        e.energy_normal = static_cast<float>(energy_normal);
        e.energy_tangential = static_cast<float>(energy_tangential);
        e.energy_rolling = static_cast<float>(energy_rolling);
        e.impact_speed = impact_pending ? impact_speed : 0.0f;
        e.pair = pair;
        e.kind = kind;
        impact_pending = false;
        segment_start = time;
        energy_normal = energy_tangential = energy_rolling = 0;
        weighted_point.setZero();
        weight = 0;
        return e;
    }
};

} // namespace drumbeat::sim
