#pragma once
/// @file energy_ledger.hpp
/// EnergyLedger: the run's energy account (docs/DESIGN.md §5) and where the threads' sums of one
/// force evaluation (ForceAccount) meet: the cumulative dissipation by mechanism, the drive work
/// of the walls, the elastic residual, and the elastic energy and drum torque of the last force
/// sample. With the particles' kinetic, rotational and gravitational energy it gives a ledger
/// row, which closes as drive_work = Δ(kinetic + rotational + gravitational + elastic) +
/// dissipated to the contact model's elastic residual (O(Δt²)).
#include "drumbeat/schema/ledger_record.hpp"
#include "drumbeat/sim/event_collector.hpp"
#include "drumbeat/sim/force_account.hpp"
#include "drumbeat/sim/particle_catalogue.hpp"
#include "drumbeat/sim/particle_state.hpp"

#include <span>

namespace drumbeat::sim {

struct EnergyLedger {
    Dissipation dissipated; ///< J, cumulative
    double drive_work = 0;  ///< J, cumulative
    double residual = 0;    ///< J, cumulative Σ elastic_residual
    double elastic = 0;     ///< J, open contacts at the last force evaluation
    double drum_torque = 0; ///< N·m about +z, at the last force evaluation

    /// Adds the threads' sums in thread order (reproducible for a thread count) and hands
    /// their events to `events` in the same order; then rethrows the first thread's failure,
    /// after clearing the force buffers of threads ≥ 1 (re-zeroed when next prepared).
    void merge(std::span<ForceAccount> accounts, EventCollector& events);
    /// The row at `time` (s) of the particles p under gravity g (m/s²): kinetic Σ ½ m |v|²,
    /// rotational Σ ½ I |ω|², gravitational −Σ m g·x (J), summed in p's index order.
    [[nodiscard]] schema::LedgerRecord record(const ParticleState& p, const Vec3& g,
                                              double time) const;
    /// The same row of every particle by id (x, v, w by id, all N; m and 1/I from `catalogue`),
    /// summed in id order (a decomposed run's writer, whose arrays may not hold them all).
    [[nodiscard]] schema::LedgerRecord record(std::span<const Vec3> x, std::span<const Vec3> v,
                                              std::span<const Vec3> w,
                                              const ParticleCatalogue& catalogue, const Vec3& g,
                                              double time) const;
    /// The row's contact sums (elastic energy, drive work, dissipation, drum torque).
    void contact_sums(schema::LedgerRecord& r) const noexcept;
    /// The cumulative sums restart from zero (the clock's reset after settling).
    void restart() noexcept {
        dissipated = {};
        drive_work = residual = 0;
    }
};

} // namespace drumbeat::sim
