#pragma once
/// @file simulation.hpp
/// The DEM domain (docs/DESIGN.md §4, §5): the public facade over the engine's parts
/// (docs/ARCHITECTURE.md "Sim internals"):
///   ParticleState   the per-particle arrays and their reordering (particle_state.hpp)
///   NeighbourList   the pair candidates, a Verlet list with skin (neighbour_list.hpp)
///   ContactStore    contact histories and episodes, per-thread tables (contact_store.hpp)
///   Partition       who owns which pairs and particles (partition.hpp)
///   the force loop  pairs and walls through ContactModel (simulation_step.cpp, force_loop_*.cpp)
///   Integrator      velocity Verlet (integrator.hpp)
///   EnergyLedger, StabilityGuard, EventCollector   the accounting (energy_ledger.hpp, ...)
///   the run loop    settle, spin-up, output cadence, stop (simulation_run.cpp)
/// with the drum as analytic rotating walls (drum_walls.hpp) and gravity. step() shows the
/// order of one step (simulation_step.cpp).
///
/// Time step Δt (s): scene.time.step if given, else time.step_fraction × the Rayleigh time of
/// the smallest particle. A warning is recorded when a Hertz contact at the reference impact speed
/// v_ref = max(ω D/2, 1 m/s) (schema::SceneFigures; or SimulationOptions::impact_speed) lasts
/// fewer than 15 steps for some pair type. Why this speed: the drum wall moves particles at no
/// more than its shell speed ω D/2, and in the rolling and cascading regimes the drums run in,
/// particles slide down the free surface in a dense layer instead of falling over the diameter,
/// so their impacts stay below about 1 m/s at laboratory sizes; a free fall over D
/// (√(2|g|D), cataracting) is the exception, not the reference. The check is insensitive to the
/// choice: t_c ∝ v^{−1/5}, so twice the speed costs 13 % of the steps per contact.
///
/// Ledger: EnergyLedger (energy_ledger.hpp). Stability guard: StabilityGuard
/// (stability_guard.hpp), StabilityError.
///
/// The caller owns the sink's begin_run/end_run (run_meta() fills everything the engine knows);
/// run() writes events, frames and ledger rows in the sink's order.
#include "drumbeat/recorder/event_sink.hpp"
#include "drumbeat/schema/run_meta.hpp"
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/contact_model.hpp"
#include "drumbeat/sim/contact_store.hpp"
#include "drumbeat/sim/domain_hooks.hpp"
#include "drumbeat/sim/drum_walls.hpp"
#include "drumbeat/sim/energy_ledger.hpp"
#include "drumbeat/sim/event_collector.hpp"
#include "drumbeat/sim/force_account.hpp"
#include "drumbeat/sim/neighbour_list.hpp"
#include "drumbeat/sim/particle_catalogue.hpp"
#include "drumbeat/sim/particle_state.hpp"
#include "drumbeat/sim/partition.hpp"
#include "drumbeat/sim/stability_guard.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace drumbeat::sim {

class SimulationCheckpoint;

struct SimulationOptions {
    double overlap_limit = 0.05;         ///< − , of the smaller radius
    double kinetic_energy_factor = 10.0; ///< −, runaway bound over E_ref
    double skin = -1;                    ///< m, Verlet skin; < 0: 0.3 × smallest radius
    double impact_speed = -1;            ///< m/s, v_ref for the steps-per-contact check; < 0: auto
    std::size_t event_batch_size = 4096;
    // threads and sort_every_rebuilds: the one set of defaults of every run; drumbeat-sim
    // (--threads, --sort-every) and sim_bench read theirs from here.
    /// Re-sort the particles in Morton order of their position (spatial_order.hpp) every this
    /// many neighbour-list rebuilds, for memory locality; 0 = never (particle i stays particle i).
    /// Frames, the run meta's particle table, events and messages always use particle ids.
    unsigned sort_every_rebuilds = 20;
    /// OpenMP threads of the step (force_account.hpp); 0 = omp_get_max_threads() at
    /// construction (OMP_NUM_THREADS, else every core). Results are reproducible for a fixed
    /// thread count.
    int threads = 0;
    /// Evaluate the touching pairs ContactBatch::kLanes at a time in SIMD lanes
    /// (contact_batch.hpp); false: one by one through ContactModel::evaluate (the oracle). The
    /// same law (contact_model.hpp), the same physics to rounding.
    bool pair_batches = true;
    /// Split the pair list and the particles among the threads in proportion to their measured
    /// speeds, re-chosen at every neighbour rebuild (thread_range.hpp rebalanced_shares):
    /// faster where the cores do not run at one speed (a shared VM), but the grouping of the
    /// force sums then follows the timing, so a run is not bit-for-bit reproducible (the same
    /// physics to rounding). false: fixed, equal shares (reproducible for a thread count).
    bool balance_by_time = false;
};

struct RunProgress {
    double time = 0;     ///< s
    double end_time = 0; ///< s
    std::uint64_t steps = 0;
    std::uint64_t events = 0;
};

class Simulation {
public:
    friend class SimulationCheckpoint; ///< saves and restores the state (simulation_checkpoint.hpp)
    explicit Simulation(const schema::Scene& scene, SimulationOptions options = {});

    /// Adds a particle of `species` (index into scene.species); returns its index (= its id).
    std::uint32_t add_particle(int species, const Vec3& x, const Vec3& v = Vec3::Zero(),
                               const Vec3& omega = Vec3::Zero());
    /// Adds scene.particles (explicit placement).
    void add_scene_particles();

    void set_sink(recorder::EventSink* sink) noexcept { m_events.set_sink(sink); }
    /// The work decomposed among processes (domain_hooks.hpp, docs/MPI.md); null (the default):
    /// one process. Set before the first step; the hooks must outlive the simulation's steps.
    void set_domain(DomainHooks* domain) noexcept {
        m_domain = domain;
        m_forces_ready = false;
    }
    /// With a domain, each rank advances only its own particles between neighbour rebuilds:
    /// this gives every rank (`everywhere`) or rank 0 alone (false: the writer) every
    /// particle's current state from its owner (collective: every rank calls it at the same
    /// step). run() gathers onto rank 0 before each frame and ledger row and before it
    /// returns. Call it before reading gathered_state(), frame() or ledger() after step(). The
    /// state goes into a buffer by id on the ranks it reaches (gathered_state()), which frame(),
    /// ledger() and a checkpoint's capture read there: a rank's own arrays (positions() …) are
    /// left as they are (stale for other ranks' particles). Without a domain it does nothing.
    void gather_state(bool everywhere = true);
    /// With a domain: every particle's x, v, ω by id (index = id, all N) as of the last
    /// gather_state() on a rank it reached (rank 0; every rank with `everywhere`), empty spans
    /// on the others. Without a domain: empty (positions() with ids() hold the state).
    [[nodiscard]] GatheredState gathered_state() const noexcept {
        return m_domain != nullptr ? m_domain->gathered() : GatheredState{};
    }
    /// A flag polled once per step by run() and settle(): when it becomes true they return early
    /// (after handing pending events to the sink). Used for SIGINT/SIGTERM.
    void set_stop_flag(const std::atomic<bool>* flag) noexcept { m_stop = flag; }
    [[nodiscard]] bool stop_requested() const noexcept {
        return m_stop != nullptr && m_stop->load(std::memory_order_relaxed);
    }
    /// Drum speed (rad/s about +z) after spin-up; the scene's speed by default. With
    /// drum.spin_up > 0 the speed of a step is ω_0 + (omega − ω_0) · min(1, t / spin_up), t from
    /// the start of rotation, ω_0 the speed there (drum_omega_start()).
    void set_drum_omega(double omega);
    /// The drum speed of the current step (rad/s), spin-up applied.
    [[nodiscard]] double drum_omega() const noexcept { return m_omega; }
    /// The drum speed at the start of rotation (rad/s): 0 after settling; for a branch, the
    /// speed its saved state had (SimulationCheckpoint::restore_as_start).
    [[nodiscard]] double drum_omega_start() const noexcept { return m_omega_start; }
    /// The speed the spin-up reaches (rad/s).
    [[nodiscard]] double drum_omega_target() const noexcept { return m_omega_target; }

    /// Advances `duration` (s), writing events, frames and ledger rows every
    /// output.frame_interval (and one at t = 0 on the first call); `progress` is called at each
    /// frame. Flushes pending events at the end.
    void run(double duration, const std::function<void(const RunProgress&)>& progress = {});
    /// One time step (no frames or ledger rows).
    void step();
    /// Settles with the drum at rest for at most max_time (s) or until the mean speed is below
    /// speed_threshold (m/s); then resets the clock and the energy account to zero (events of
    /// the settling phase are counted but not sent to the sink). Returns the settling time.
    double settle(double max_time, double speed_threshold = 1e-3);
    /// Hands pending events to the sink.
    void flush_events() { m_events.flush(); }
    /// At the end of a run whose duration is not a multiple of output.frame_interval: a frame
    /// and a ledger row of the state now, so that the file's last frame is the end state and
    /// its ledger covers every event. Nothing when the last frame is of this step. It does not
    /// move the frame schedule (a later run() writes the frames it would have written).
    void write_final_output();

    [[nodiscard]] schema::LedgerRecord ledger() const;
    /// Every particle's x and v in id order (float); with a domain, from gathered_state(), and
    /// on a rank the last gather did not reach its time alone (no arrays: its sink, the funnel,
    /// forwards rank 0's frame).
    [[nodiscard]] schema::Frame frame() const;
    [[nodiscard]] schema::RunMeta run_meta() const;

    [[nodiscard]] double time() const noexcept { return m_time; }
    [[nodiscard]] double time_step() const noexcept { return m_dt; }
    [[nodiscard]] std::uint64_t steps() const noexcept { return m_steps; }
    /// The run's particles (every rank of a decomposed run: all of them).
    [[nodiscard]] std::size_t size() const noexcept { return m_catalogue.size(); }
    /// The particles this process's arrays hold (positions() and the other accessors by
    /// index): size() in one process; a rank of a decomposed run holds its own and its list
    /// region's (set_domain).
    [[nodiscard]] std::size_t held() const noexcept { return m_p.size(); }
    [[nodiscard]] std::span<const Vec3> positions() const { return m_p.x; }
    [[nodiscard]] std::span<const Vec3> velocities() const { return m_p.v; }
    [[nodiscard]] std::span<const Vec3> angular_velocities() const { return m_p.w; }
    [[nodiscard]] std::span<const double> radii() const { return m_p.radius; }
    [[nodiscard]] std::span<const double> masses() const { return m_p.mass; }
    /// Every particle's species and static values, by id (a decomposed rank's arrays may not
    /// hold them all).
    [[nodiscard]] const ParticleCatalogue& catalogue() const noexcept { return m_catalogue; }
    /// The id of the particle at each index: index order changes when sorting is on
    /// (SimulationOptions::sort_every_rebuilds); ids are the order of add_particle().
    [[nodiscard]] std::span<const std::uint32_t> ids() const { return m_p.id; }
    /// Spatial re-sorts done so far.
    [[nodiscard]] std::uint64_t sorts() const noexcept { return m_sorts; }
    /// Re-sorts the particles now (normally done by SimulationOptions::sort_every_rebuilds):
    /// every per-particle array moves into Morton order and the neighbour list and contact
    /// histories are relabelled. Until the next neighbour rebuild every force sum runs in the
    /// same order as without the sort, so the trajectory is bit-for-bit the same.
    void sort_particles();
    /// Threads the step runs on.
    [[nodiscard]] int threads() const noexcept { return m_partition.threads(); }
    /// Changes the thread count between steps (≥ 1; ConfigError otherwise). The following steps
    /// sum forces in the new count's order: the same physics, other rounding.
    void set_threads(int threads);
    /// The threads' shares of the pair list (by the split's weights) and of the particles, from
    /// now on (ConfigError unless one positive, finite share per thread; they are normalised
    /// to Σ = 1). balance_by_time sets them itself at every rebuild; set_threads() resets them
    /// to equal, the fixed split.
    void set_thread_shares(std::span<const double> shares);
    [[nodiscard]] std::span<const double> thread_shares() const noexcept {
        return m_partition.shares();
    }
    /// SimulationOptions::balance_by_time.
    [[nodiscard]] bool balance_by_time() const noexcept { return m_options.balance_by_time; }
    /// SimulationOptions::pair_batches between steps.
    void set_pair_batches(bool on) noexcept { m_options.pair_batches = on; }
    /// Candidate pairs in the neighbour list (touching or within the skin).
    [[nodiscard]] std::size_t candidate_pairs() const noexcept {
        return m_neighbours.pairs().size();
    }
    /// Neighbour-list builds so far.
    [[nodiscard]] std::uint64_t neighbour_builds() const noexcept { return m_neighbours.builds(); }
    [[nodiscard]] const std::vector<std::string>& warnings() const noexcept { return m_warnings; }
    [[nodiscard]] const schema::PairTable& pair_table() const noexcept { return m_pair_table; }
    [[nodiscard]] const PairProperties& pair_properties(std::size_t pair) const {
        return m_props.at(pair);
    }
    [[nodiscard]] double min_steps_per_contact() const noexcept { return m_steps_per_contact; }
    [[nodiscard]] double impact_reference_speed() const noexcept { return m_v_ref; }

    [[nodiscard]] const Dissipation& dissipation() const noexcept { return m_ledger.dissipated; }
    [[nodiscard]] double drive_work() const noexcept { return m_ledger.drive_work; }
    /// Σ elastic_residual (J): the discretisation error of the conservative normal force.
    [[nodiscard]] double elastic_residual() const noexcept { return m_ledger.residual; }
    [[nodiscard]] double elastic_energy() const noexcept { return m_ledger.elastic; }
    [[nodiscard]] std::uint64_t event_count() const noexcept { return m_events.count(); }
    [[nodiscard]] std::uint64_t closed_event_count() const noexcept {
        return m_events.closed_count();
    }
    /// Σ event energies in double (J).
    [[nodiscard]] double event_energy() const noexcept { return m_events.total_energy(); }
    /// Energy accumulated in still-open contacts since their last event (J).
    [[nodiscard]] double open_contact_energy() const;
    /// The open contacts this process evaluates (with a domain: its pairs and its particles'
    /// walls, so that the sum over the ranks is the run's).
    [[nodiscard]] std::size_t open_contacts() const;
    /// The open contacts this process evaluates, by particle id: pairs (smaller id first) and
    /// walls (second = schema::kWallId − wall index), in no particular order. With a domain
    /// (set_domain) only this rank's pairs and walls; the others' records it still holds are
    /// out of date until the next rebuild.
    [[nodiscard]] std::vector<schema::EventIds> open_contact_ids() const;
    /// The wall contact records this process holds (WallContactStore): one per open wall
    /// contact of its particles; with a domain, of the particles this rank owns alone (a rank
    /// releases those of the particles it hands over).
    [[nodiscard]] std::size_t wall_records() const noexcept {
        return m_contacts.walls.open_contacts();
    }

private:
    /// What the force region does after the forces (step order in simulation_step.cpp).
    enum class AfterForces : std::uint8_t { nothing, second_half_kick };

    // The step (simulation_step.cpp).
    void prepare_forces(); ///< the first force sample, once after a change of the state
    /// Steps 3 to 7 of a step: the neighbours (re-sort, rebuild) when stale, the forces of the
    /// current positions, then (second_half_kick) each thread's particles' second half kick.
    /// Returns whether a particle left the drum (false with nothing); the kinetic energy is in
    /// the accounts.
    bool sample_forces(double dt, bool stale, AfterForces after);
    void clear_thread_sums();   ///< ForceAccount sums cleared, force buffers pointed at
    void point_force_buffers(); ///< the accounts' force buffers sized and pointed at
    /// The next id's species and static values into the catalogue (ConfigError for a species
    /// the scene lacks): add_particle's first half, and all that add_particles needs (the
    /// restore builds the arrays).
    void catalogue_particle(int species);
    // The arrays under a domain (simulation_domain_arrays.cpp).
    /// Particles of these ids appended to every per-particle array (DomainView::append).
    void append_particles(std::span<const std::uint32_t> ids);
    /// Every per-particle array cut to the particles `keep` marks, in their order
    /// (DomainHooks::kept_particles); the list relabelled, the force buffers pointed anew.
    /// Returns whether the arrays lost more than an eighth (their spare capacity released, and
    /// the list's; the caller releases the contact store's after its pack).
    bool compact_particles(std::span<const std::uint8_t> keep);
    void rebuild_neighbours();
    /// sort_particles' order under a domain's groups (DomainHooks::sort_groups).
    [[nodiscard]] std::vector<std::uint32_t> grouped_order(std::span<const std::uint8_t> group,
                                                           double cell_size) const;
    /// The force region: pairs by pair range, barrier, then per particle range the threads'
    /// buffers added, the walls, and the second half kick. A failure met by one thread stops
    /// its loops only (the state is then mid-step); it is rethrown by the ledger's merge.
    bool force_region(double dt, AfterForces after);
    void add_thread_forces(std::size_t begin, std::size_t end);
    /// With a domain: the second half kick of this rank's particles, after the forces were
    /// exchanged.
    /// next_stale: whether the next drift makes this rank's list stale (Integrator::NextDrift).
    bool kick_region(const Vec3* x_build, double limit2, bool& next_stale);
    [[nodiscard]] DomainView domain_view();
    /// With a domain: the owned particles of [begin, end).
    [[nodiscard]] std::span<const std::uint32_t> owned_in(std::size_t begin, std::size_t end) const;
    void repack_contacts(); ///< the tables after a change of the thread count or shares
    [[nodiscard]] StepClock clock() const noexcept { return {m_time, m_steps, m_dt}; }

    // The force loop: pairs (force_loop_pairs.cpp), walls (force_loop_walls.cpp), the follow-up
    // of every contact (contact_follow_up.hpp). An error is stored in a.failure (not thrown).
    void pair_range(std::size_t begin, std::size_t end, ContactTable& table, ForceAccount& a,
                    double dt) noexcept;
    [[gnu::always_inline]] inline void pair_loop(std::size_t begin, std::size_t end,
                                                 ContactTable& table, ForceAccount& a, double dt);
    /// The pairs listed by pair_loop() (a.touching[0, count)), one by one or in batches.
    [[gnu::always_inline]] inline void
    listed_pairs_one_by_one(std::size_t count, ContactTable& table, ForceAccount& a, double dt);
    [[gnu::always_inline]] inline void listed_pairs_batched(std::size_t count, ContactTable& table,
                                                            ForceAccount& a, double dt);
    [[gnu::always_inline]] inline void scatter_lane(const ContactBatch& b, std::size_t l,
                                                    std::uint32_t i, std::uint32_t j,
                                                    std::uint8_t pair, ContactEpisode& episode,
                                                    bool was_open, ForceAccount& a);
    void wall_range(std::size_t begin, std::size_t end, ForceAccount& a, double dt) noexcept;
    [[gnu::always_inline]] inline void wall_loop(std::size_t begin, std::size_t end,
                                                 ForceAccount& a, double dt);
    /// One pair by ContactModel::evaluate (the one-by-one loop, and the rebuild's closing of a
    /// contact missing from the new list).
    void process_pair(std::uint32_t i, std::uint32_t j, const Vec3& d, double dist2,
                      TrackedContact& c, double dt, ForceAccount& a);
    [[gnu::always_inline]] inline void pair_kernel(std::uint32_t i, std::uint32_t j, const Vec3& d,
                                                   double dist2, TrackedContact& c, double dt,
                                                   ForceAccount& a);
    [[gnu::always_inline]] inline void
    process_wall(std::uint32_t i, WallKind wall, TrackedWallContact& c, double dt, ForceAccount& a);
    /// The follow-up of one evaluated contact, pair (j) or wall (kWall): forces, overlap
    /// check, account().
    template <bool kWall>
    [[gnu::always_inline]] inline void
    apply_contact(std::uint32_t i, std::uint32_t j, const ContactForce& f, const Vec3& normal,
                  double overlap, std::uint8_t pair, ContactEpisode& episode, ForceAccount& a);
    [[gnu::always_inline]] inline void account(ContactEpisode& episode, const ContactForce& f,
                                               const Vec3& point, std::uint8_t pair,
                                               schema::EventIds ids, ForceAccount& a) const;
    [[noreturn]] void fail_overlap(schema::EventIds ids, double overlap, double r_min) const;

    // The run loop (simulation_run.cpp).
    void write_output();
    // The guard's tests and sums (simulation_guard.cpp).
    /// The end of a step: the guard's check when a particle left the drum (`outside`) or the
    /// kinetic energy (J) is not within the bound; decomposed, the ranks' (every rank throws
    /// the same StabilityError).
    void check_stability(bool outside, double kinetic);
    /// Σ |v| over the particles (m/s); decomposed, the run's (collective).
    [[nodiscard]] double speed_sum();
    /// The guard's E_ref from the particles now (decomposed: collective).
    void update_energy_reference();
    /// ω_0 + (ω_target − ω_0) · min(1, t / drum.spin_up), t from the time origin (the start of
    /// rotation after settling, or of a branch), ω_0 = m_omega_start; ω_target when spin_up is 0.
    [[nodiscard]] double spun_up_omega() const noexcept;

    // Scene and the contact physics of each pair type.
    schema::Scene m_scene;
    SimulationOptions m_options;
    ContactModel m_model;
    DrumWalls m_walls;
    schema::PairTable m_pair_table;
    std::vector<PairProperties> m_props; ///< by pair-table index
    std::vector<std::uint8_t> m_pair_of; ///< species a × b → pair index
    std::vector<std::uint8_t> m_wall_of; ///< species → pair index of (species, wall)
    Vec3 m_gravity;
    double m_dt = 0;
    double m_v_ref = 0;
    double m_steps_per_contact = 0;

    // The parts.
    ParticleState m_p;
    ParticleCatalogue m_catalogue; ///< every particle's species and static values, by id
    NeighbourList m_neighbours;
    ContactStore m_contacts;
    Partition m_partition;
    std::vector<ForceAccount> m_accounts; ///< one per thread
    EventCollector m_events;
    EnergyLedger m_ledger;
    StabilityGuard m_guard;

    // The run's clock and drum.
    double m_omega = 0;        ///< rad/s, the drum speed of the current step
    double m_omega_target = 0; ///< rad/s, the speed after spin-up (set_drum_omega)
    double m_omega_start = 0;  ///< rad/s, the speed at the time origin (spin-up from it)
    double m_time = 0;
    double m_time_origin = 0;
    std::uint64_t m_steps = 0;
    std::uint64_t m_steps_since_origin = 0;
    bool m_forces_ready = false;
    /// With a domain: the run's stale test of the next drift, from the last agree, and whether
    /// it holds for the next step (nothing changed the state since; a restore clears it).
    bool m_next_stale = false;
    bool m_next_stale_agreed = false;
    std::uint64_t m_frames_written = 0;
    std::uint64_t m_sorts = 0;
    std::vector<std::string> m_warnings;
    const std::atomic<bool>* m_stop = nullptr;
    DomainHooks* m_domain = nullptr;
};

} // namespace drumbeat::sim
