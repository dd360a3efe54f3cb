#pragma once
/// @file ledger_record.hpp
/// One row of the energy ledger (`/ledger/*`, one row per frame), docs/DESIGN.md §5.
/// All energies in J, cumulative since the start of the run (t = 0) except the state energies,
/// which are the values at `time`. Torque in N·m about +z (the drum axis).
///
/// Balance: drive_work = Δ(kinetic + rotational + gravitational + elastic)
///                       + dissipated_normal + dissipated_tangential + dissipated_rolling
/// where the dissipated terms include the energy of contacts still open at `time`.
#include <array>
#include <cstddef>
#include <string_view>
#include <type_traits>

namespace drumbeat::schema {

struct LedgerRecord {
    double time;              ///< s
    double kinetic;           ///< J, Σ ½ m v²
    double rotational;        ///< J, Σ ½ I ω²
    double gravitational;     ///< J, Σ −m g·x (zero at the axis)
    double elastic;           ///< J, energy stored in open contacts (normal + tangential springs)
    double drive_work;        ///< J, ∫ torque·ω_drum dt
    double dissipated_normal; ///< J, normal damping, cumulative
    double dissipated_tangential; ///< J, tangential damping + Coulomb slip, cumulative
    double dissipated_rolling;    ///< J, rolling friction, cumulative
    double drum_torque;           ///< N·m, torque the drive applies to the drum at `time`
};

static_assert(std::is_trivially_copyable_v<LedgerRecord>);
static_assert(sizeof(LedgerRecord) == 10 * sizeof(double));

/// Column names of the ledger, in struct order (HDF5 `/ledger/<name>`, wire column order).
inline constexpr std::array<std::string_view, 10> kLedgerColumns = {"time",
                                                                    "kinetic",
                                                                    "rotational",
                                                                    "gravitational",
                                                                    "elastic",
                                                                    "drive_work",
                                                                    "dissipated_normal",
                                                                    "dissipated_tangential",
                                                                    "dissipated_rolling",
                                                                    "drum_torque"};

} // namespace drumbeat::schema
