#pragma once
/// @file phase_rates.hpp
/// The speed of each phase of a `drumbeat-sim` run — settling (drum at rest), spin-up (the drum
/// accelerating over drum.spin_up) and developed rotation — with the open contacts per particle
/// that explain it. A step costs a fixed amount per particle plus an amount per touching pair, so a
/// resting or rigidly turning bed (2–3 open contacts per particle) steps at about half the
/// particle-steps/s of a cascading one (about 1): the summary shows both rates so that a slow
/// first second reads as the bed's state, not as the engine slowing down.
///
/// Intervals are attributed whole to the phase of the simulated time at their end (the run loop
/// reports once per frame interval), so an interval that straddles the end of the spin-up counts
/// as rotation.
#include <array>
#include <cstdint>
#include <string>

namespace drumbeat::sim::app {

class PhaseRates {
public:
    enum class Phase : std::uint8_t { settling, spin_up, rotation };

    /// Adds `steps` steps covering `simulated` s of simulated time in `wall` s of wall-clock time,
    /// with `contacts_per_particle` open contacts per particle (pairs and walls, each once) at the
    /// interval's end; the mean contact figure of a phase is weighted by steps.
    void add(Phase phase, std::uint64_t steps, double simulated, double wall,
             double contacts_per_particle);

    /// The phase of the run's simulated time t (s from the start of rotation) for a spin-up of
    /// `spin_up` s (0 = none).
    [[nodiscard]] static Phase rotation_phase(double t, double spin_up) noexcept;

    struct Totals {
        std::uint64_t steps = 0;
        double simulated = 0;      ///< s
        double wall = 0;           ///< s
        double contact_weight = 0; ///< Σ steps · contacts per particle
        [[nodiscard]] double contacts_per_particle() const noexcept;
    };
    [[nodiscard]] const Totals& totals(Phase phase) const noexcept;

    /// One line per phase that ran: simulated and wall time, M particle-steps/s, open contacts
    /// per particle and M contact-steps/s; each line begins with `indent` (the first with `head`).
    [[nodiscard]] std::string report(std::size_t particles, const std::string& head,
                                     const std::string& indent) const;

private:
    std::array<Totals, 3> m_totals{};
};

} // namespace drumbeat::sim::app
