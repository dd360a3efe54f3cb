#pragma once
/// @file simulation.hpp
/// The DEM domain (docs/DESIGN.md §4, §5): particle state (structure of arrays, double precision,
/// an original id per particle), the drum as analytic rotating walls, gravity, the pair candidates
/// (NeighbourList, a Verlet list with skin), per-contact history aligned with the pair list and
/// per particle for the three walls, the exact energy account, collision events and the ledger.
///
/// Integrator: velocity Verlet (kick ½Δt, drift Δt, forces, kick ½Δt), chosen over symplectic
/// Euler because it is second order at the same cost (one force evaluation per step) and its
/// energy identity is exact per step: with the same force sample used by the two half kicks
/// around it, ΔE_kin over a step equals the trapezoid work of the two samples, which is what the
/// contact model accounts (contact_model.hpp). Damping and history use the half-step velocities.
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
/// Ledger (schema::LedgerRecord, docs/DESIGN.md §5): drive_work = Δ(kinetic + rotational +
/// gravitational + elastic) + dissipated, to the contact model's elastic residual (O(Δt²)).
///
/// Stability guard (StabilityError): non-finite state, kinetic energy above
/// kinetic_energy_factor × E_ref (E_ref = M(|g|D + ½(ωD/2)²) + initial kinetic energy), an
/// overlap above overlap_limit × the smaller radius, a particle centre outside the drum.
///
/// The caller owns the sink's begin_run/end_run (run_meta() fills everything the engine knows);
/// run() writes events, frames and ledger rows in the sink's order.
#include "drumbeat/recorder/event_sink.hpp"
#include "drumbeat/schema/run_meta.hpp"
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/contact_episode.hpp"
#include "drumbeat/sim/contact_model.hpp"
#include "drumbeat/sim/drum_walls.hpp"
#include "drumbeat/sim/event_collector.hpp"
#include "drumbeat/sim/force_account.hpp"
#include "drumbeat/sim/neighbour_list.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace drumbeat::sim {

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
    explicit Simulation(const schema::Scene& scene, SimulationOptions options = {});

    /// Adds a particle of `species` (index into scene.species); returns its index (= its id).
    std::uint32_t add_particle(int species, const Vec3& x, const Vec3& v = Vec3::Zero(),
                               const Vec3& omega = Vec3::Zero());
    /// Adds scene.particles (explicit placement).
    void add_scene_particles();

    void set_sink(recorder::EventSink* sink) noexcept { m_events.set_sink(sink); }
    /// A flag polled once per step by run() and settle(): when it becomes true they return early
    /// (after handing pending events to the sink). Used for SIGINT/SIGTERM.
    void set_stop_flag(const std::atomic<bool>* flag) noexcept { m_stop = flag; }
    [[nodiscard]] bool stop_requested() const noexcept {
        return m_stop != nullptr && m_stop->load(std::memory_order_relaxed);
    }
    /// Drum speed (rad/s about +z) after spin-up; the scene's speed by default. With
    /// drum.spin_up > 0 the speed of a step is omega · min(1, t / spin_up).
    void set_drum_omega(double omega);
    /// The drum speed of the current step (rad/s), spin-up applied.
    [[nodiscard]] double drum_omega() const noexcept { return m_omega; }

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

    [[nodiscard]] schema::LedgerRecord ledger() const;
    [[nodiscard]] schema::Frame frame() const;
    [[nodiscard]] schema::RunMeta run_meta() const;

    [[nodiscard]] double time() const noexcept { return m_time; }
    [[nodiscard]] double time_step() const noexcept { return m_dt; }
    [[nodiscard]] std::uint64_t steps() const noexcept { return m_steps; }
    [[nodiscard]] std::size_t size() const noexcept { return m_x.size(); }
    [[nodiscard]] std::span<const Vec3> positions() const { return m_x; }
    [[nodiscard]] std::span<const Vec3> velocities() const { return m_v; }
    [[nodiscard]] std::span<const Vec3> angular_velocities() const { return m_w; }
    [[nodiscard]] std::span<const double> radii() const { return m_radius; }
    [[nodiscard]] std::span<const double> masses() const { return m_mass; }
    /// The id of the particle at each index: index order changes when sorting is on
    /// (SimulationOptions::sort_every_rebuilds); ids are the order of add_particle().
    [[nodiscard]] std::span<const std::uint32_t> ids() const { return m_id; }
    /// Spatial re-sorts done so far.
    [[nodiscard]] std::uint64_t sorts() const noexcept { return m_sorts; }
    /// Re-sorts the particles now (normally done by SimulationOptions::sort_every_rebuilds):
    /// every per-particle array moves into Morton order and the neighbour list and contact
    /// histories are relabelled. Until the next neighbour rebuild every force sum runs in the
    /// same order as without the sort, so the trajectory is bit-for-bit the same.
    void sort_particles();
    /// Threads the step runs on.
    [[nodiscard]] int threads() const noexcept { return m_threads; }
    /// Changes the thread count between steps (≥ 1; ConfigError otherwise). The following steps
    /// sum forces in the new count's order: the same physics, other rounding.
    void set_threads(int threads);
    /// The threads' shares of the pair list (by the split's weights) and of the particles, from
    /// now on (ConfigError unless one positive, finite share per thread; they are normalised
    /// to Σ = 1). balance_by_time sets them itself at every rebuild; set_threads() resets them
    /// to equal, the fixed split.
    void set_thread_shares(std::span<const double> shares);
    [[nodiscard]] std::span<const double> thread_shares() const noexcept { return m_shares; }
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

    [[nodiscard]] const Dissipation& dissipation() const noexcept { return m_dissipated; }
    [[nodiscard]] double drive_work() const noexcept { return m_drive_work; }
    /// Σ elastic_residual (J): the discretisation error of the conservative normal force.
    [[nodiscard]] double elastic_residual() const noexcept { return m_residual; }
    [[nodiscard]] double elastic_energy() const noexcept { return m_elastic; }
    [[nodiscard]] std::uint64_t event_count() const noexcept { return m_events.count(); }
    [[nodiscard]] std::uint64_t closed_event_count() const noexcept {
        return m_events.closed_count();
    }
    /// Σ event energies in double (J).
    [[nodiscard]] double event_energy() const noexcept { return m_events.total_energy(); }
    /// Energy accumulated in still-open contacts since their last event (J).
    [[nodiscard]] double open_contact_energy() const;
    [[nodiscard]] std::size_t open_contacts() const;

private:
    // A pair contact fills exactly four cache lines (160 + 72 bytes, aligned), the unit the pair
    // loop prefetches; a wall contact adds the drum's torque history.
    struct alignas(64) TrackedContact {
        ContactHistory history;
        ContactEpisode episode;
    };
    struct TrackedWallContact {
        WallContactHistory history;
        ContactEpisode episode;
    };
    /// The records of the pair contacts open in one thread's range of the pair list
    /// (simulation_contacts.cpp): dense, in pair order after each rebuild (so the pair loop
    /// walks them forwards), new contacts in released slots or at the end until the next one.
    /// One cache line or more each: the tables of two threads side by side shared a line, and
    /// every acquire/release of one thread (writing its vectors' ends) evicted the other
    /// thread's copy of its records' pointer (false sharing).
    struct alignas(64) ContactTable {
        std::vector<TrackedContact> records;
        std::vector<std::uint32_t> released;
        std::uint32_t acquire();
        void release(std::uint32_t slot) { released.push_back(slot); }
    };

    void prepare_forces(); ///< the first force sample, once after a change of the state
    void reset_forces();   ///< F = m g, T = 0
    /// First half kick, drift and force reset of particles [begin, end); true if one of them
    /// moved more than √limit2 from x_build (the neighbour list is stale).
    bool kick_drift(std::size_t begin, std::size_t end, const Vec3* x_build,
                    double limit2) noexcept;
    /// Second half kick of [begin, end): kinetic = Σ m v² + I ω²; true if one left the drum.
    bool second_kick(std::size_t begin, std::size_t end, double& kinetic) noexcept;
    /// The forces of the current positions; stale_list: rebuild the neighbours first. With
    /// finish, each thread then gives its particles the step's second half kick (second_kick)
    /// in the same parallel region, as soon as their walls are done: a particle's force is final
    /// once its own thread has added the other threads' buffers and its wall contacts. Returns
    /// whether a particle left the drum (false without finish); the kinetic sums are in the
    /// accounts. A failure met by one thread stops its loops only: the state is then mid-step.
    bool compute_forces(double dt, bool stale_list, bool finish = false);
    void rebuild_pairs();
    void prepare_accounts();
    void split_pairs();
    void find_pair_reach(std::size_t t); ///< m_pair_reach[t] from the list and the split
    /// Splits the pair list for the thread count and moves the records of the open contacts
    /// (source[k]: pair k's record, or null) into one table per thread, in pair order.
    void pack_contacts(std::span<TrackedContact* const> source);
    /// For each pair k of a list with the given slots, split by m_scratch_split into the tables
    /// m_scratch_tables (the state before a rebuild or a new split): its record, or null.
    void records_by_pair(std::span<const std::int32_t> slots, std::vector<TrackedContact*>& out);
    void repack_contacts(); ///< pack_contacts() of the current records (thread count changed)
    [[nodiscard]] TrackedContact* pair_record(std::size_t k); ///< null: not in contact
    /// The pairs [begin, end) of the list; an error is stored in a.failure (not thrown).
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
    /// The walls of particles [begin, end); an error is stored in a.failure (not thrown).
    void wall_range(std::size_t begin, std::size_t end, ForceAccount& a, double dt) noexcept;
    [[gnu::always_inline]] inline void wall_loop(std::size_t begin, std::size_t end,
                                                 ForceAccount& a, double dt);
    void add_thread_forces(std::size_t begin, std::size_t end);
    /// Thread t's particles (kicks, force sums, walls): m_particle_split, set with the pair
    /// split; thread_range() when the count changed since.
    [[nodiscard]] std::pair<std::size_t, std::size_t> particle_range(int t) const noexcept;
    void rebalance(); ///< balance_by_time: new shares from the threads' busy times
    void merge_accounts();
    void process_pair(std::uint32_t i, std::uint32_t j, const Vec3& d, double dist2,
                      TrackedContact& c, double dt, ForceAccount& a);
    /// process_pair()'s body, inlined into the pair loop (compiled there once per instruction
    /// set of its clones, simulation_step.cpp).
    [[gnu::always_inline]] inline void pair_kernel(std::uint32_t i, std::uint32_t j, const Vec3& d,
                                                   double dist2, TrackedContact& c, double dt,
                                                   ForceAccount& a);
    [[gnu::always_inline]] inline void
    process_wall(std::uint32_t i, WallKind wall, TrackedWallContact& c, double dt, ForceAccount& a);
    /// The follow-up of one evaluated contact, pair (j) or wall (kWall): forces, overlap
    /// check, account() (simulation_step.cpp).
    template <bool kWall>
    [[gnu::always_inline]] inline void
    apply_contact(std::uint32_t i, std::uint32_t j, const ContactForce& f, const Vec3& normal,
                  double overlap, std::uint8_t pair, ContactEpisode& episode, ForceAccount& a);
    // Inlined into apply_contact (simulation_step.cpp, the only caller) so that the contact
    // model's result stays in registers instead of being stored for the call.
    [[gnu::always_inline]] inline void account(ContactEpisode& episode, const ContactForce& f,
                                               const Vec3& point, std::uint8_t pair,
                                               schema::EventIds ids, ForceAccount& a) const;
    void check_state(double kinetic);
    void update_energy_reference();
    void write_output();
    [[noreturn]] void fail_overlap(schema::EventIds ids, double overlap, double r_min) const;
    [[noreturn]] void fail(int failure, std::int64_t particle, const std::string& what,
                           const std::string& advice) const;

    schema::Scene m_scene;
    SimulationOptions m_options;
    ContactModel m_model;
    DrumWalls m_walls;
    schema::PairTable m_pair_table;
    std::vector<PairProperties> m_props; ///< by pair-table index
    std::vector<std::uint8_t> m_pair_of; ///< species a × b → pair index
    std::vector<std::uint8_t> m_wall_of; ///< species → pair index of (species, wall)
    Vec3 m_gravity;
    double m_omega = 0;        ///< rad/s, the drum speed of the current step
    double m_omega_target = 0; ///< rad/s, the speed after spin-up (set_drum_omega)
    /// ω_target · min(1, t / drum.spin_up), t from the time origin (the start of rotation after
    /// settling); ω_target when spin_up is 0.
    [[nodiscard]] double spun_up_omega() const noexcept;
    double m_dt = 0;
    double m_v_ref = 0;
    double m_steps_per_contact = 0;

    // Particle state (SoA).
    std::vector<Vec3> m_x, m_v, m_w, m_f, m_t;
    std::vector<double> m_radius, m_mass, m_inv_mass, m_inv_inertia;
    std::vector<std::uint8_t> m_species;
    std::vector<std::uint32_t> m_id;

    NeighbourList m_neighbours;
    /// Aligned with m_neighbours.pairs(): the slot of pair k's record in the table of the
    /// thread whose range holds k, or −1 (not in contact). The pair loop rejects the many
    /// candidates that neither touch nor were touching without loading any record.
    std::vector<std::int32_t> m_pair_slot;
    std::vector<ContactTable> m_contact_tables; ///< one per thread
    std::vector<ContactTable> m_scratch_tables;
    std::vector<std::int32_t> m_scratch_slots;
    std::vector<std::size_t> m_scratch_split;
    std::vector<TrackedContact*> m_scratch_source;
    std::vector<TrackedContact*> m_scratch_old_records;
    std::vector<std::array<TrackedWallContact, kWallCount>> m_wall_contacts;
    /// Bit w set: wall contact w of the particle is open (the walls' m_pair_slot).
    std::vector<std::uint8_t> m_wall_active;
    /// sort_particles() gathers into these and swaps them with the state's arrays.
    struct SortScratch {
        std::vector<std::vector<Vec3>> vec3;
        std::vector<std::vector<double>> real;
        std::vector<std::uint8_t> species;
        std::vector<std::uint32_t> id;
        std::vector<std::array<TrackedWallContact, kWallCount>> walls;
        std::vector<std::uint8_t> wall_active;
    };
    SortScratch m_sort_scratch;
    EventCollector m_events;
    int m_threads = 1;
    std::vector<ForceAccount> m_accounts;      ///< one per thread
    std::vector<std::size_t> m_pair_split;     ///< thread t takes pairs [split[t], split[t+1])
    std::vector<std::size_t> m_particle_split; ///< and particles [split[t], split[t+1])
    /// The particles thread t's pairs reach: [first, second) holds every i and j of its range,
    /// so its force buffer is zero outside (add_thread_forces() reads that span only).
    std::vector<std::pair<std::size_t, std::size_t>> m_pair_reach;
    std::vector<double> m_shares; ///< of the work per thread, Σ = 1
    bool m_equal_shares = true;   ///< the fixed split (integer boundaries)

    double m_time = 0;
    double m_time_origin = 0;
    std::uint64_t m_steps = 0;
    std::uint64_t m_steps_since_origin = 0;
    bool m_forces_ready = false;
    std::uint64_t m_frames_written = 0;
    double m_energy_limit = 0;
    std::uint64_t m_sorts = 0;

    Dissipation m_dissipated;
    double m_drive_work = 0;
    double m_residual = 0;
    double m_elastic = 0;     ///< open contacts, at the last force evaluation
    double m_drum_torque = 0; ///< N·m, at the last force evaluation
    std::vector<std::string> m_warnings;
    const std::atomic<bool>* m_stop = nullptr;
};

} // namespace drumbeat::sim
