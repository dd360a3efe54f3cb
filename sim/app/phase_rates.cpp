#include "phase_rates.hpp"

#include <fmt/format.h>

namespace drumbeat::sim::app {

void PhaseRates::add(Phase phase, std::uint64_t steps, double simulated, double wall,
                     double contacts_per_particle) {
    Totals& t = m_totals[static_cast<std::size_t>(phase)];
    t.steps += steps;
    t.simulated += simulated;
    t.wall += wall;
    t.contact_weight += static_cast<double>(steps) * contacts_per_particle;
}

PhaseRates::Phase PhaseRates::rotation_phase(double t, double spin_up) noexcept {
    return spin_up > 0.0 && t <= spin_up ? Phase::spin_up : Phase::rotation;
}

double PhaseRates::Totals::contacts_per_particle() const noexcept {
    return steps > 0 ? contact_weight / static_cast<double>(steps) : 0.0;
}

const PhaseRates::Totals& PhaseRates::totals(Phase phase) const noexcept {
    return m_totals[static_cast<std::size_t>(phase)];
}

std::string PhaseRates::report(std::size_t particles, const std::string& head,
                               const std::string& indent) const {
    static constexpr std::array<const char*, 3> kNames{"settling", "spin-up", "rotation"};
    std::string out;
    for (std::size_t k = 0; k < m_totals.size(); ++k) {
        const Totals& t = m_totals[k];
        if (t.steps == 0) {
            continue;
        }
        const double particle_steps = static_cast<double>(t.steps) * static_cast<double>(particles);
        const double contacts = t.contacts_per_particle();
        const double rate = t.wall > 0 ? particle_steps / t.wall : 0.0;
        out += fmt::format("{}{:<9} {:.3f} s in {:.1f} s wall: {:.3g} M particle-steps/s, {:.2f} "
                           "open contacts per particle ({:.3g} M contact-steps/s)\n",
                           out.empty() ? head : indent, kNames[k], t.simulated, t.wall, rate * 1e-6,
                           contacts, rate * contacts * 1e-6);
    }
    return out;
}

} // namespace drumbeat::sim::app
