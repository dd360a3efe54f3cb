#pragma once
/// @file energy_floor.hpp
/// How negative a dissipated energy in a run may be before a reader calls it corrupt.
///
/// The engine accounts each mechanism's dissipation per step as minus the work of its force over
/// the step's displacement (contact_model.hpp). Their sum, an event's total, is >= 0 in exact
/// arithmetic and stays >= 0 in real runs but for round-off. The split between the mechanisms
/// is not sign-definite in discrete time: the tangential part is −work − ΔU_t of the rotated,
/// rescaled spring, and a real tiny-drum run holds tangential parts down to −8.6e-8 J (351 of
/// 326,028 events, against a largest event of 2.2e-4 J) and normal parts down to −2.4e-12 J,
/// with every total > 0. A corrupt value is larger by orders of magnitude. Both floors are
/// relative to the largest collision energy the run can hold:
///
///   E_ref = ½ m_max v_ref²,  m_max = ρ π d³ / 6 of the heaviest species,
///   v_ref = max(ω D / 2, 1 m/s)  (the impact speed of the steps-per-contact check);
///   total >= −1e-6 · E_ref   (round-off only);
///   part  >= −E_ref          (no mechanism can give back more than the largest collision).
///
/// Paper scene (12 mm steel balls, 40 rpm in a 0.3 m drum): E_ref ≈ 3.5e-3 J.
#include "drumbeat/schema/run_meta.hpp"

namespace drumbeat::schema {

/// The most negative energies (J, <= 0) a reader accepts in an event of a run; every value must
/// also be finite.
struct EnergyFloors {
    double total = 0.0; ///< /events/energy
    double part = 0.0;  ///< /events/energy_normal, _tangential, _rolling
};

/// The floors of this run (above). A run whose species or drum are not finite gets 0 for both.
[[nodiscard]] EnergyFloors energy_floors(const RunMeta& meta);

} // namespace drumbeat::schema
