#pragma once
/// @file energy_floor.hpp
/// How negative a dissipated energy in a run may be before a reader calls it corrupt.
///
/// The engine accounts each mechanism's dissipation per step as minus the work of its force over
/// the step's displacement (contact_model.hpp). Over a whole collision the sum is >= 0 but for
/// round-off; the split between the mechanisms, and the share of an enduring contact that one
/// segment event carries, are not sign-definite in discrete time: the tangential part is
/// −work − ΔU_t of the rotated, rescaled spring, which a later segment of the same contact may
/// give back. Real runs hold tangential parts down to −8.6e-8 J (a tiny drum: 351 of 326,028
/// events, largest event 2.2e-4 J) and segment totals down to −5.3e-9 J (paper-F10-n40, 0.27 s:
/// 405 of 1,197,993 events, all segments of long contacts). A corrupt value is larger by orders
/// of magnitude. One floor, relative to the largest collision energy the run can hold, serves
/// totals and parts:
///
///   E_ref = ½ m_max v_ref²,  m_max = ρ π d³ / 6 of the heaviest species,
///   v_ref = max(ω D / 2, 1 m/s)  (the impact speed of the steps-per-contact check);
///   total, part >= −E_ref  (no event can give back more than the largest collision holds).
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
