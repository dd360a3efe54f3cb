#pragma once
/// @file domain_hooks.hpp
/// DomainHooks: where a decomposition of the work among processes (ranks) enters the step of
/// Simulation (docs/MPI.md). Without hooks (the default) the step is the single-process one,
/// bit for bit. With hooks, every rank holds the whole particle state and runs the same step;
/// the hooks decide which pairs and which particles' walls this rank evaluates (the masks) and
/// make the ranks agree again:
///   before_rebuild   at a neighbour rebuild, before the re-sort: every rank gets the contact
///                    records the other ranks evaluated since the last rebuild (the histories
///                    and open episodes travel to whichever rank evaluates the pair next)
///   after_rebuild    after the list is rebuilt and packed: the masks of the new list
///   exchange_forces  after the pair and wall loops, before the second half kick: the forces
///                    and torques summed over the ranks (every rank gets the same sums), a
///                    failure on any rank rethrown on every rank, the stop request shared
/// A rank's ledger sums and events then cover its own contacts only: the run's totals are
/// their sums over the ranks (the MPI event funnel adds them up for the run file).
#include "drumbeat/sim/contact_store.hpp"
#include "drumbeat/sim/force_account.hpp"
#include "drumbeat/sim/neighbour_list.hpp"
#include "drumbeat/sim/particle_state.hpp"
#include "drumbeat/sim/partition.hpp"
#include "drumbeat/sim/stability_guard.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <cstdint>
#include <span>

namespace drumbeat::sim {

/// The engine's parts a hook may read and write (between the parallel regions of a step).
struct DomainView {
    ParticleState& particles;
    NeighbourList& neighbours;
    ContactStore& contacts;
    Partition& partition;
    std::span<ForceAccount> accounts;
    Vec3 gravity;
    StepClock clock;
};

class DomainHooks {
public:
    DomainHooks() = default;
    DomainHooks(const DomainHooks&) = delete;
    DomainHooks& operator=(const DomainHooks&) = delete;
    virtual ~DomainHooks() = default;

    virtual void before_rebuild(const DomainView& view) = 0;
    virtual void after_rebuild(const DomainView& view) = 0;
    virtual void exchange_forces(const DomainView& view) = 0;
    /// By pair of the neighbour list: 1 where this rank evaluates the pair; null before the
    /// first rebuild (then every pair).
    [[nodiscard]] virtual const std::uint8_t* pair_mask() const noexcept = 0;
    /// By particle index: 1 where this rank evaluates the particle's wall contacts.
    [[nodiscard]] virtual const std::uint8_t* particle_mask() const noexcept = 0;
    /// Whether this rank closes an open contact missing from a rebuilt list (exactly one rank
    /// does: the state is the same on every rank at that point).
    [[nodiscard]] virtual bool closes_missing_contacts() const noexcept = 0;
};

} // namespace drumbeat::sim
