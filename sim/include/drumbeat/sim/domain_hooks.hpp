#pragma once
/// @file domain_hooks.hpp
/// DomainHooks: where a decomposition of the work among processes (ranks) enters the step of
/// Simulation (docs/MPI.md). Without hooks (the default) the step is the single-process one,
/// bit for bit. With hooks, a rank's arrays hold the particles it owns and those of its list
/// region (kept_particles: the others are dropped after each rebuild, and those entering the
/// region appended before it, DomainView::append; ids stay the run's) and it advances only
/// those it owns (particle_mask); the hooks decide which pairs and which particles' walls this
/// rank evaluates (the masks) and make the ranks agree. Between rebuilds a rank's copies of
/// particles that are neither its own nor its ghosts are stale: nothing of its step may read
/// them.
///   before_rebuild   at a neighbour rebuild, before the re-sort: the new slabs, the
///                    particles of this rank's list region its arrays lack appended, their
///                    current state from their owners, and the wall records of the particles
///                    that change owner sent to the new owner (a rank keeps those of its own)
///   list_region      after the re-sort, before the list is built: the particles this rank's
///                    list covers (its slab and a halo, whose copies are current): each rank
///                    lists the pairs it evaluates and those of other ranks that reach its
///                    particles
///   hand_over        after the new list carried the histories it keeps: the records of pairs
///                    that another rank evaluates now go to that rank, this rank takes those of
///                    its own pairs (the histories and open episodes travel with their pairs)
///   kept_particles   after hand_over: the particles the arrays keep (the others dropped)
///   after_rebuild    after the list is rebuilt and packed: the masks of the new list, the
///                    ghosts, and the forces of the step restarted (gravity on owned particles)
///   forces_reset     after Integrator::reset_forces: the particles this rank does not own
///                    start from zero (their owner holds gravity)
///   post_ghosts      after the drift of boundary_particles(), before that of
///                    inner_particles(): their new state sent (after_drift completes it)
///   after_drift      after the first half kick and drift of the owned particles: whether the
///                    list is stale on any rank (unless the last agree said it already), and the
///                    ghosts' new state from their owners
///   post_ghost_forces  after the pair loop, before the wall loop: the forces on ghosts sent
///                    (exchange_forces completes it)
///   exchange_forces  after the pair and wall loops: the forces on ghosts added to their
///                    owners' particles
///   agree            after the second half kick: the kinetic energy and the guard's
///                    out-of-drum test summed over the ranks, a failure on any rank rethrown on
///                    every rank, the stop request shared, and whether the next step's drift
///                    makes the list stale on any rank (Integrator::NextDrift): so the next
///                    after_drift needs no reduction of its own
///   check_stability  after agree's out-of-drum test or kinetic energy above the guard's
///                    bound, and at a rebuild whose z names a failing particle: each rank tests
///                    its own particles, the ranks agree on the one to name (the lowest failing
///                    id, its values from its owner) and every rank throws the same
///                    StabilityError
///   sum              values summed over the ranks in rank order (settle()'s speed test, the
///                    guard's energy reference): the same bits on every rank
///   drain_events     every kDrainSteps steps of a run: the ranks' events to the writer
///   gather           every particle's state from its owner, onto every rank (tests)
///                    or onto rank 0 alone (before a frame, a ledger row, a checkpoint: rank 0
///                    writes them), into a buffer by id (gathered()): the output reads it there,
///                    not in the rank's ParticleState
///   collect          for a checkpoint: every rank's records, forces and running sums onto one
///                    rank (SimulationCheckpoint::capture assembles the one-process layout)
/// A rank's ledger sums and events then cover its own contacts only: the run's totals are
/// their sums over the ranks (the MPI event funnel adds them up for the run file).
#include "drumbeat/sim/contact_store.hpp"
#include "drumbeat/sim/domain_times.hpp"
#include "drumbeat/sim/drum_walls.hpp"
#include "drumbeat/sim/force_account.hpp"
#include "drumbeat/sim/neighbour_list.hpp"
#include "drumbeat/sim/particle_catalogue.hpp"
#include "drumbeat/sim/particle_state.hpp"
#include "drumbeat/sim/partition.hpp"
#include "drumbeat/sim/stability_guard.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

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
    const DrumWalls* walls = nullptr;      ///< the drum (StabilityGuard's containment test)
    const StabilityGuard* guard = nullptr; ///< its tests and messages (check_stability)
    /// Every particle's species and static values by id; its size is the run's particle count
    /// (the arrays may hold fewer: kept_particles).
    const ParticleCatalogue* catalogue = nullptr;
    /// Appends the particles of these ids to every per-particle array (their static values from
    /// the catalogue, their state zero until the caller writes it, no wall contact open);
    /// before_rebuild calls it for the particles of its list region the arrays lack.
    std::function<void(std::span<const std::uint32_t>)> append;
};

/// Every particle's state by id (index = id, all N) as DomainHooks::gather left it on a rank
/// it reached; empty spans where there is none (no domain, or a rank the gather did not reach).
struct GatheredState {
    std::span<const Vec3> x; ///< m
    std::span<const Vec3> v; ///< m/s
    std::span<const Vec3> w; ///< rad/s
};

/// One rank's share of a checkpoint: the records of the pairs and particles it evaluates, the
/// forces of the particles it owns, and its running sums (the ledger's, the event counts).
struct RankShare {
    std::vector<std::uint32_t> pairs; ///< by record: its pair's ids, smaller first (two values)
    std::vector<TrackedContact> pair_records;
    std::vector<std::uint32_t> particles; ///< ids, by row of wall_active, force, torque
    std::vector<std::uint8_t> wall_active;
    /// the three wall records of each particle whose wall_active is not zero, in their order
    std::vector<std::array<TrackedWallContact, kWallCount>> walls;
    std::vector<Vec3> force;
    std::vector<Vec3> torque;
    /// by row of particles: its position at the list's build (a rank's copies of other ranks'
    /// particles may be stale), or empty: no list built
    std::vector<Vec3> build_position;
    std::vector<double> sums; ///< the same length on every rank
};

class DomainHooks {
public:
    DomainHooks() = default;
    DomainHooks(const DomainHooks&) = delete;
    DomainHooks& operator=(const DomainHooks&) = delete;
    virtual ~DomainHooks() = default;

    /// An open pair record whose pair the rebuilt list lacks (for the caller to close).
    struct Missing {
        PairIJ pair;
        TrackedContact* record;
    };

    virtual void before_rebuild(const DomainView& view) = 0;
    /// By particle index: 1 where this rank's list takes the particle (NeighbourList::build).
    [[nodiscard]] virtual std::span<const std::uint8_t> list_region(const DomainView& view) = 0;
    /// `source`: by pair of the new list, the record it carried (or null), updated to this
    /// rank's records; `left`: by pair of the old list (`old_pairs`), the records nothing
    /// carried. Returns the open records of the pairs this rank evaluates that no list holds.
    [[nodiscard]] virtual std::vector<Missing> hand_over(const DomainView& view,
                                                         std::span<TrackedContact*> source,
                                                         std::span<TrackedContact* const> left,
                                                         std::span<const PairIJ> old_pairs) = 0;
    virtual void after_rebuild(const DomainView& view) = 0;
    virtual void forces_reset(const DomainView& view) = 0;
    /// `stale`: this rank's test; returns every rank's. `agreed`: `stale` is every rank's
    /// already (from the last agree), returned as it is.
    [[nodiscard]] virtual bool after_drift(const DomainView& view, bool stale, bool agreed) = 0;
    virtual void exchange_forces(const DomainView& view) = 0;
    /// The first halves of after_drift's and exchange_forces' messages (called by the thread
    /// that calls the other hooks, inside a parallel region whose other threads wait).
    virtual void post_ghosts(const DomainView& view) = 0;
    virtual void post_ghost_forces(const DomainView& view) = 0;
    /// `outside`, `kinetic`, `next_stale`: this rank's, replaced by the run's (the same on every
    /// rank).
    virtual void agree(const DomainView& view, bool& outside, double& kinetic,
                       bool& next_stale) = 0;
    /// Collective: StabilityGuard::check of the run, each rank testing the particles it owns
    /// (`kinetic`: the run's, J). Throws the same StabilityError on every rank: the lowest
    /// failing id's non-finite state or escape, else (kinetic above the bound) the fastest
    /// particle (the lowest id of the largest |v|); returns when nothing fails.
    virtual void check_stability(const DomainView& view, double kinetic) = 0;
    /// Collective: each value replaced by its sum over the ranks, added in rank order.
    virtual void sum(std::span<double> values) = 0;
    /// Collective, between steps, after each rank's events were handed to its sink: the events
    /// the ranks keep for the writer go to it now (Simulation::run, every kDrainSteps steps,
    /// so that what a rank keeps between frames stays bounded). Nothing by default.
    virtual void drain_events() {}
    static constexpr std::uint64_t kDrainSteps = 128;
    /// `everywhere`: onto every rank; false: onto rank 0 (the writer) alone.
    virtual void gather(const DomainView& view, bool everywhere) = 0;
    /// What the last gather() left on this rank (empty: it reached another rank alone, or
    /// none was made). Nothing by default.
    [[nodiscard]] virtual GatheredState gathered() const noexcept { return {}; }
    /// Collective: every rank's `share` onto one rank's, concatenated in rank order, the sums
    /// added in rank order; returns true on that rank (which then holds them), false on the
    /// others.
    [[nodiscard]] virtual bool collect(RankShare& share) = 0;
    /// Whether this rank holds the run's running sums (the ledger's, the event counts) after a
    /// restore from a checkpoint; exactly one rank does (the others' start from zero, so that
    /// their sum over the ranks is the checkpoint's).
    [[nodiscard]] virtual bool holds_run_totals() const noexcept = 0;
    /// The pairs this rank evaluates, ascending (those pair_mask() marks); empty before the
    /// first rebuild.
    [[nodiscard]] virtual std::span<const std::uint32_t> evaluated_pairs() const noexcept = 0;
    /// The particles this rank owns, ascending (those particle_mask() marks); empty before the
    /// first rebuild.
    [[nodiscard]] virtual std::span<const std::uint32_t> owned_particles() const noexcept = 0;
    /// owned_particles() in two, ascending: those another rank holds as ghosts (the drift
    /// moves them first, and post_ghosts sends them) and the others.
    [[nodiscard]] virtual std::span<const std::uint32_t> boundary_particles() const noexcept = 0;
    [[nodiscard]] virtual std::span<const std::uint32_t> inner_particles() const noexcept = 0;
    /// By pair of the neighbour list: 1 where this rank evaluates the pair; null before the
    /// first rebuild (then every pair).
    [[nodiscard]] virtual const std::uint8_t* pair_mask() const noexcept = 0;
    /// By particle index: 1 where this rank owns the particle (advances it, evaluates its wall
    /// contacts); null before the first rebuild (then every particle).
    [[nodiscard]] virtual const std::uint8_t* particle_mask() const noexcept = 0;
    /// Where this rank's step time goes (domain_times.hpp), or null: not timed.
    [[nodiscard]] virtual DomainTimes* times() noexcept { return nullptr; }
    /// At a re-sort (after before_rebuild): a group by particle index, or empty; the particles
    /// are ordered by group first, then by their Morton key (so a rank's own particles come
    /// first, its region's copies next, the rest last: each rank's work is one stretch of
    /// memory). Empty keeps the plain Morton order. The Morton grid is laid over the particles
    /// of groups below kStaleGroup alone; those of kStaleGroup (copies that enter no pair and no
    /// sum) follow them in their old order, so their positions shape nothing.
    static constexpr std::uint8_t kStaleGroup = 2;
    [[nodiscard]] virtual std::span<const std::uint8_t> sort_groups(const DomainView& /*view*/) {
        return {};
    }
    /// After the list is rebuilt and the histories handed over, before the records are packed:
    /// by particle index, 1 for the particles this rank keeps in its arrays (its list region),
    /// 0 for those it drops (they hold no record and enter no pair of the new list); or empty:
    /// keep every particle.
    [[nodiscard]] virtual std::span<const std::uint8_t> kept_particles() { return {}; }

    /// At a restore from a checkpoint, before the arrays are built: every particle's z by id
    /// (the checkpoint's: the same on every rank), the run's catalogue and the list's skin.
    /// Returns by id kRestoreOwned for the particles this rank owns from now until the first
    /// rebuild, kRestoreHeld for the others its arrays keep (its list region's), 0 for those it
    /// drops; or empty: keep every particle (the default; every rank then holds the run). The
    /// restore keeps the records of the pairs whose smaller id this rank owns and the wall
    /// records of its own particles, and may keep more particles (the partners of those pairs).
    static constexpr std::uint8_t kRestoreHeld = 1;
    static constexpr std::uint8_t kRestoreOwned = 2;
    [[nodiscard]] virtual std::vector<std::uint8_t>
    restore_region(std::span<const double> /*z*/, const ParticleCatalogue& /*catalogue*/,
                   double /*skin*/) {
        return {};
    }
    /// After a restore that kept a region (restore_region), with the arrays in place.
    virtual void restored(const DomainView& /*view*/) {}
    /// Whether owned_particles() names this rank's particles: after the first rebuild, and from
    /// a restore that kept a region; false while every rank holds and advances every particle
    /// (a start before its first rebuild, where the whole-state paths apply).
    [[nodiscard]] virtual bool owns_part() const noexcept { return particle_mask() != nullptr; }
};

} // namespace drumbeat::sim
