#pragma once
// The follow-up of every evaluated contact, written once for the pairs (force_loop_pairs.cpp)
// and the walls (force_loop_walls.cpp): forces and torques added, the overlap bound checked,
// the energies and events accounted. Included by those two files only (the definitions are
// forced inline into their loops).
#include "drumbeat/sim/simulation.hpp"

namespace drumbeat::sim {

// The follow-up of every evaluated contact: body 2 is particle j, or the drum wall (kWall, j
// unused). Forces and torques added, the overlap bound checked, the energies and events
// accounted. Every input is read before the first store: Eigen's SSE stores may alias
// anything, so a member read after one is reloaded through `this`.
template <bool kWall>
inline void Simulation::apply_contact(std::uint32_t i, std::uint32_t j, const ContactForce& f,
                                      const Vec3& normal, double overlap, std::uint8_t pair,
                                      ContactEpisode& episode, ForceAccount& a) {
    const double r_i = m_p.radius[i];
    const double r_min = kWall ? r_i : std::min(r_i, m_p.radius[j]);
    const double overlap_bound = m_options.overlap_limit * r_min;
    const Vec3 x_i = m_p.x[i];
    const schema::EventIds ids{m_p.id[i], kWall ? schema::kWallId : m_p.id[j]};
    Vec3* const force = a.force;
    Vec3* const torque = a.torque;
    if constexpr (!kWall) {
        force[j] += f.force;
    }
    force[i] -= f.force;
    torque[i] += f.torque_1;
    if constexpr (!kWall) {
        torque[j] += f.torque_2;
    }
    if (overlap > overlap_bound) {
        fail_overlap(ids, overlap, r_min);
    }
    const Vec3 point = x_i + (r_i - 0.5 * overlap) * normal;
    account(episode, f, point, pair, ids, a);
}

inline void Simulation::account(ContactEpisode& episode, const ContactForce& f, const Vec3& point,
                                std::uint8_t pair, schema::EventIds ids, ForceAccount& a) const {
    a.dissipated.normal += f.dissipated_normal;
    a.dissipated.tangential += f.dissipated_tangential;
    a.dissipated.rolling += f.dissipated_rolling;
    a.residual += f.elastic_residual;
    a.elastic += f.elastic_energy;
    if (f.opened) {
        episode.begin(m_time, f.approach_speed);
    }
    episode.add(f.dissipated_normal, f.dissipated_tangential, f.dissipated_rolling, point);
    if (f.closed) {
        const double e = episode.energy();
        a.events.push_back(
            {episode.take_event(m_time, schema::EventKind::closed, pair, point), ids, e});
        return;
    }
    const double interval = m_scene.output.segment_interval;
    if (interval > 0.0 && m_time - episode.segment_start >= interval - 0.5 * m_dt) {
        const double e = episode.energy();
        a.events.push_back(
            {episode.take_event(m_time, schema::EventKind::segment, pair, point), ids, e});
    }
}

} // namespace drumbeat::sim
