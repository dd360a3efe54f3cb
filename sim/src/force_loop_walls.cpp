// The force loop over the drum walls (Simulation::force_region, simulation_step.cpp): one
// thread's range of particles against the cylinder and the two caps.
#include "contact_follow_up.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "hot_clones.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>

namespace drumbeat::sim {

// Walls: most particles touch none. The gates below are the overlap tests of
// DrumWalls::contact without its square root (cylinder: ρ + r > R ⇔ ρ² > (R − r)²), so only
// touching particles and open contacts (which must see their separation) are evaluated. As for
// the pairs, the particles to evaluate are listed first and the records of their open contacts
// (280 bytes each, in the pool of wall_contact_store.hpp) prefetched a few ahead.
DRUMBEAT_HOT_CLONES
void Simulation::wall_range(std::size_t begin, std::size_t end, ForceAccount& a,
                            double dt) noexcept {
    try { // nothing may unwind through a clone (hot_clones.hpp)
        wall_loop(begin, end, a, dt);
    } catch (...) {
        a.failure = std::current_exception();
    }
}

inline void Simulation::wall_loop(std::size_t begin, std::size_t end, ForceAccount& a, double dt) {
    const double big_r = m_walls.radius();
    const double length = m_walls.length();
    a.force = m_p.f.data();
    a.torque = m_p.t.data();
    std::vector<std::uint32_t>& todo = a.at_walls;
    todo.clear();
    const auto consider = [&](std::size_t k) {
        const Vec3& x = m_p.x[k];
        const double r = m_p.radius[k];
        const double reach = big_r - r;
        const unsigned open = m_contacts.walls.active[k];
        const bool cylinder =
            (open & 1U) != 0 || reach <= 0.0 || x.x() * x.x() + x.y() * x.y() > reach * reach;
        const bool low = (open & 2U) != 0 || x.z() < r;
        const bool high = (open & 4U) != 0 || x.z() + r > length;
        const unsigned mask = (cylinder ? 1U : 0U) | (low ? 2U : 0U) | (high ? 4U : 0U);
        if (mask != 0) {
            todo.push_back(static_cast<std::uint32_t>(8 * k + mask));
        }
    };
    if (m_domain == nullptr || m_domain->particle_mask() == nullptr) {
        for (std::size_t k = begin; k < end; ++k) {
            consider(k);
        }
    } else { // decomposed (domain_hooks.hpp): the walls of this rank's particles only
        for (const std::size_t k : owned_in(begin, end)) {
            consider(k);
        }
    }
    constexpr std::size_t kAhead = 4;
    constexpr std::size_t kRecordLines = (sizeof(TrackedWallContact) + 63) / 64;
    WallContactStore& store = m_contacts.walls;
    for (std::size_t m = 0; m < todo.size(); ++m) {
        if (m + kAhead < todo.size()) {
            const std::uint32_t next = todo[m + kAhead];
            for (std::size_t wall = 0; wall < kWallCount; ++wall) {
                const std::int32_t s = store.slot(next / 8, wall);
                if ((next & (1U << wall)) != 0 && s != WallContactStore::kNone) {
                    const char* record = reinterpret_cast<const char*>(&store.record(s));
                    for (std::size_t line = 0; line <= kRecordLines; ++line) {
                        __builtin_prefetch(record + 64 * line, 1);
                    }
                }
            }
        }
        const std::uint32_t i = todo[m] / 8;
        const unsigned mask = todo[m] % 8;
        // A wall left out of the mask was not open, and stays closed. An open contact is
        // updated in its record; a wall without one is evaluated in the zeroed fresh_wall,
        // which is kept aside when it opened (WallContactStore::settle stores it).
        unsigned still_open = 0;
        for (std::size_t wall = 0; wall < kWallCount; ++wall) {
            if ((mask & (1U << wall)) == 0) {
                continue;
            }
            const std::int32_t s = store.slot(i, wall);
            const bool was_open = s != WallContactStore::kNone;
            TrackedWallContact& c = was_open ? store.record(s) : a.fresh_wall;
            process_wall(i, static_cast<WallKind>(wall), c, dt, a);
            if (c.history.active) {
                still_open |= 1U << wall;
                if (!was_open) {
                    a.opened_walls.push_back({i, static_cast<std::uint32_t>(wall), c});
                    c = TrackedWallContact{};
                }
            } else if (was_open) {
                store.forget(i, wall);
                a.closed_walls.push_back(s);
            }
        }
        store.active[i] = static_cast<std::uint8_t>(still_open);
    }
}

inline void Simulation::process_wall(std::uint32_t i, WallKind wall, TrackedWallContact& c,
                                     double dt, ForceAccount& a) {
    const WallContact wc = m_walls.contact(wall, m_p.x[i], m_p.radius[i]);
    if (!c.history.active && wc.overlap <= 0.0) {
        return;
    }
    ContactGeometry g;
    g.normal = wc.normal;
    g.overlap = wc.overlap;
    g.lever_1 = m_p.radius[i];
    g.lever_2 = 0.0;
    g.velocity_1 = m_p.v[i];
    g.omega_1 = m_p.w[i];
    g.velocity_2 = DrumWalls::velocity(m_omega, wc.point);
    g.omega_2 = Vec3(0.0, 0.0, m_omega);
    const auto pair = m_wall_of[m_p.species[i]];
    const ContactForce f = m_model.evaluate(m_props[pair], g, c.history, dt);
    a.drive_work -= f.work_on_2;
    a.drum_torque -= (wc.point.cross(f.force) + f.torque_2).z();
    apply_contact<true>(i, i, f, g.normal, g.overlap, pair, c.episode, a);
}

} // namespace drumbeat::sim
