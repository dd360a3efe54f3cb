// The stability guard's tests of Simulation (stability_guard.hpp) and the sums over the
// particles that every rank of a decomposed run must agree on. One process tests and sums its
// arrays as they are; with a domain (domain_hooks.hpp) each rank tests and sums the particles
// it owns and the domain reduces the ranks' results (check_stability, sum), so that no rank
// reads the state of a particle it does not hold current and every rank decides alike.
#include "drumbeat/sim/simulation.hpp"

#include <array>

namespace drumbeat::sim {

// The end of a step: outside and kinetic are the run's (agreed over the ranks), so every rank
// takes the same branch.
void Simulation::check_stability(bool outside, double kinetic) {
    if (!outside && kinetic <= m_guard.energy_limit()) {
        return;
    }
    if (m_domain == nullptr) {
        m_guard.check(m_p, kinetic, clock());
    } else {
        m_domain->check_stability(domain_view(), kinetic);
    }
}

// Σ |v| (m/s): one process in index order; decomposed, each rank's own particles in index
// order, then the ranks' sums in rank order.
double Simulation::speed_sum() {
    double speed = 0;
    if (m_domain == nullptr || !m_domain->owns_part()) {
        for (const auto& v : m_p.v) {
            speed += v.norm();
        }
        return speed; // (before the first rebuild every rank holds every particle)
    }
    for (const std::uint32_t i : m_domain->owned_particles()) {
        speed += m_p.v[i].norm();
    }
    std::array<double, 1> sums{speed};
    m_domain->sum(sums);
    return sums[0];
}

// E_ref's sums (M and the kinetic energy): decomposed, once the ranks own their particles,
// each rank's own added in rank order, so that every rank holds the same bound.
void Simulation::update_energy_reference() {
    if (m_domain == nullptr || !m_domain->owns_part()) {
        m_guard.set_reference(m_p, m_gravity, m_scene.drum.diameter, m_omega_target);
        return;
    }
    std::array<double, 2> sums{0.0, 0.0}; // M (kg), kinetic energy (J)
    for (const std::uint32_t i : m_domain->owned_particles()) {
        sums[0] += m_p.mass[i];
        sums[1] += 0.5 * m_p.mass[i] * m_p.v[i].squaredNorm() +
                   0.5 / m_p.inv_inertia[i] * m_p.w[i].squaredNorm();
    }
    m_domain->sum(sums);
    m_guard.set_reference(sums[0], sums[1], m_gravity, m_scene.drum.diameter, m_omega_target);
}

} // namespace drumbeat::sim
