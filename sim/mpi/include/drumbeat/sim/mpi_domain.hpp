#pragma once
/// @file mpi_domain.hpp
/// MpiDomain: the work of one Simulation divided among the ranks of an MPI communicator in
/// axial slabs (docs/MPI.md, docs/DECISIONS.md "MPI decomposition").
///
/// A rank's arrays hold the particles of its list region (slab and halo) alone: it advances
/// those it owns, and the copies of the others are current at a rebuild. After each rebuild it
/// drops the particles that left its region (kept_particles) and before it appends those that
/// entered (take_region); ids are the run's, the static values by id in the catalogue, and
/// rank 0's frames, ledger rows and checkpoints read the state gathered by id (gathered()).
/// Ranks name particles by id in every message (each re-sorts its arrays by itself). At a
/// neighbour rebuild that cuts new faces (mpi_migrate.cpp) every rank gets every particle's z
/// from its owner (8 B each); then the drum is cut along its axis (+z) into one slab per rank
/// (slab_boundaries), with the boundaries z_1 < … < z_{R−1} at the quantiles of the particles' work
/// weights (scene key `decomposition.balance` = "work", the default; the weights are counted from
/// the last list and gathered in id order with the z) or of their count (so each slab holds about
/// N/R particles); they move with the charge (with the work balance's tolerance, once the slabs'
/// work drifts past it; a rebuild that keeps them gathers no z). Rank r owns the
/// particles with z_r ≤ z < z_{r+1} (z_0 = −∞, z_R = +∞) and evaluates:
///   - the wall contacts of the particles it owns;
///   - the pairs whose particle of smaller id it owns: a pair that straddles two slabs is
///     evaluated by exactly one rank, which holds its one history and open episode, emits its
///     one event and books its energy once.
/// Each owner then sends each rank x, v and ω of its particles in that rank's region. Each rank
/// builds its own neighbour list, over the particles of its slab and a halo of
/// 2 r_max + skin on either side (list_region): the whole list's pairs of those particles,
/// which hold the pairs it evaluates and those of its neighbours that reach its particles (its
/// ghost lists follow from them without a message). Between rebuilds the ownership is fixed.
/// At a rebuild (mpi_records.cpp) a rank hands the open pair records of the pairs another rank
/// evaluates now to that rank, named by the particles' ids, and sends the three wall records
/// (open or not: a closed wall record still shapes the next contact) of each of its particles
/// that changes owner. So a pair or particle whose owner changes carries its history to the new
/// owner. Per step (GhostExchange): the ghosts' x, v, ω from their owners, sent once the owners'
/// boundary particles have drifted (post_ghosts) and received after the rest's drift; the
/// forces on ghosts back to their owners, sent after the pair loop and received after the wall
/// loop; after the second half kick, one MPI_Allgather of 40 B a rank: the kinetic energy and the
/// out-of-drum test (summed in rank order, the same bits on every rank), a failure (an overlap
/// above the limit), a stop request (SIGINT/SIGTERM on any rank), and whether the next drift
/// makes the list stale (Integrator::NextDrift: every rank rebuilds at the same step): every rank
/// then throws the failing rank's message, or stops after the same step. The first step after a
/// restore tests its drift instead (one MPI_Iallreduce overlapping the ghosts' exchange).
/// When the guard's test trips (a particle out of the drum, the kinetic energy above the bound,
/// or a rebuild's z naming a failing particle) each rank tests the particles it owns and the
/// ranks agree on the one to name, the lowest failing id, with its owner's values
/// (check_stability, mpi_guard.cpp): no rank reads the state of another rank's particles for it.
///
/// Communication per step: 72 B per ghost forward, 48 B per ghost back, 40 B a rank for the
/// agreement; per rebuild that cuts new faces 8 N B gathered by each rank and 72 B per particle
/// of another rank's region, per rebuild that keeps them (keep_faces, mpi_faces_kept.cpp: the
/// owners that change sent to every rank, the regions' states by id) 8 B per owner change and
/// 80 B per particle of another rank's region; plus the records (320 B per open pair contact that
/// changes rank, about 800 B per particle that changes owner for the walls). Memory per rank:
/// arrays of its region's particles (wall records for those it owns alone), N owners, z and indices
/// by id (about 30 B a particle of the run). A restore from a checkpoint keeps a rank's region of
/// the first cut alone (restore_region), though every rank reads the whole checkpoint (docs/MPI.md
/// "Limits").
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/domain_hooks.hpp"
#include "drumbeat/sim/ghost_exchange.hpp"

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <mpi.h>
#include <span>
#include <vector>

namespace drumbeat::sim {

/// What the decomposition did, summed since construction (this rank's view).
struct MpiDomainStats {
    std::uint64_t rebuilds = 0;        ///< neighbour rebuilds seen
    std::uint64_t exchanges = 0;       ///< force exchanges (one per force sample)
    std::uint64_t bytes_sent = 0;      ///< B this rank sent (ghosts, gathers, records, agreements)
    std::uint64_t owned_particles = 0; ///< Σ over rebuilds
    /// Σ over rebuilds: particles this rank does not own but one of its pairs reaches (its
    /// ghosts)
    std::uint64_t ghost_particles = 0;
    std::uint64_t straddling_pairs = 0; ///< Σ over rebuilds: candidate pairs across two slabs
    std::uint64_t migrations = 0;       ///< particles this rank took over from another at a rebuild
    std::uint64_t cuts = 0; ///< rebuilds that cut new faces (the others kept the last ones)
    /// rebuilds that kept the faces and gathered no z (keep_faces; the others gathered every
    /// particle's z)
    std::uint64_t kept_faces = 0;
    std::uint64_t moved_pair_records = 0; ///< open pair records received from another rank
    std::uint64_t moved_wall_records = 0; ///< particles' wall records received
    /// Σ over force samples: what this rank evaluated (the work of its slab; the counts of each
    /// rebuild, held until the next): owned particles, candidate pairs, pairs with an open
    /// contact, open wall contacts
    std::uint64_t particle_samples = 0;
    std::uint64_t candidate_samples = 0;
    std::uint64_t touching_samples = 0;
    std::uint64_t wall_samples = 0;
    /// B this rank sent at rebuilds (the z gather, the regions' states, the records)
    std::uint64_t rebuild_bytes = 0;
    /// Σ over rebuilds: the particles this rank's arrays held (its own and its region's)
    std::uint64_t held_particles = 0;
    /// particles appended to this rank's arrays as they entered its list region
    std::uint64_t appended_particles = 0;
};

class MpiDomain final : public DomainHooks {
public:
    /// `local_stop`: this rank's stop request (a signal handler's flag), or null.
    explicit MpiDomain(MPI_Comm comm, const std::atomic<bool>* local_stop = nullptr);

    void before_rebuild(const DomainView& view) override;
    [[nodiscard]] std::span<const std::uint8_t> list_region(const DomainView& view) override;
    [[nodiscard]] std::vector<Missing> hand_over(const DomainView& view,
                                                 std::span<TrackedContact*> source,
                                                 std::span<TrackedContact* const> left,
                                                 std::span<const PairIJ> old_pairs) override;
    void after_rebuild(const DomainView& view) override;
    void forces_reset(const DomainView& view) override;
    [[nodiscard]] bool after_drift(const DomainView& view, bool stale, bool agreed) override;
    void exchange_forces(const DomainView& view) override;
    void post_ghosts(const DomainView& view) override;
    void post_ghost_forces(const DomainView& view) override;
    void agree(const DomainView& view, bool& outside, double& kinetic, bool& next_stale) override;
    /// (mpi_guard.cpp)
    void check_stability(const DomainView& view, double kinetic) override;
    void sum(std::span<double> values) override;
    /// Calls the drain set_event_drain gave (the event funnel's).
    void drain_events() override {
        if (m_drain) {
            m_drain();
        }
    }
    void set_event_drain(std::function<void()> drain) { m_drain = std::move(drain); }
    void gather(const DomainView& view, bool everywhere) override;
    [[nodiscard]] GatheredState gathered() const noexcept override {
        return {m_ghosts.gathered_x(), m_ghosts.gathered_v(), m_ghosts.gathered_w()};
    }
    /// Onto rank 0.
    [[nodiscard]] bool collect(RankShare& share) override;
    [[nodiscard]] bool holds_run_totals() const noexcept override { return m_rank == 0; }
    [[nodiscard]] std::span<const std::uint32_t> evaluated_pairs() const noexcept override {
        return m_pairs;
    }
    [[nodiscard]] std::span<const std::uint32_t> owned_particles() const noexcept override {
        return m_owned;
    }
    [[nodiscard]] std::span<const std::uint32_t> boundary_particles() const noexcept override {
        return m_ghosts.sent();
    }
    [[nodiscard]] std::span<const std::uint32_t> inner_particles() const noexcept override {
        return m_inner;
    }
    [[nodiscard]] const std::uint8_t* pair_mask() const noexcept override {
        return m_divided ? m_pair_mask.data() : nullptr;
    }
    [[nodiscard]] const std::uint8_t* particle_mask() const noexcept override {
        return m_particle_mask.empty() ? nullptr : m_particle_mask.data();
    }
    [[nodiscard]] DomainTimes* times() noexcept override { return m_timed ? &m_times : nullptr; }
    /// 0: a particle this rank owns from this rebuild on, 1: another of its list region, 2: a
    /// stale copy (mpi_migrate.cpp).
    [[nodiscard]] std::span<const std::uint8_t> sort_groups(const DomainView& view) override;
    /// This rebuild's list region (list_region), unless set_compact(false).
    [[nodiscard]] std::span<const std::uint8_t> kept_particles() override;
    /// The first cut, from the checkpoint's z (mpi_restore.cpp): the slabs at the count
    /// quantiles, as the first rebuild cuts them, and this rank's region widened by one skin (the
    /// particles its first rebuild's region can reach after one drift), unless
    /// set_restore_whole(true).
    [[nodiscard]] std::vector<std::uint8_t> restore_region(std::span<const double> z,
                                                           const ParticleCatalogue& catalogue,
                                                           double skin) override;
    void restored(const DomainView& view) override;
    [[nodiscard]] bool owns_part() const noexcept override {
        return m_restored || particle_mask() != nullptr;
    }
    /// For tests: true makes every rank restore every particle (restore_region returns empty).
    void set_restore_whole(bool on) noexcept { m_restore_whole = on; }
    /// Whether a rank's arrays are cut to its own and its region's particles after each rebuild
    /// (on by default); off, a rank keeps every particle it ever held (stale copies outside
    /// its region).
    void set_compact(bool on) noexcept { m_compact = on; }
    /// How the slabs are cut (docs/MPI.md): at the particle-count quantiles of z (the default of
    /// this class; drumbeat-sim sets the scene's `decomposition.balance`, whose default is
    /// work), or at the quantiles of the work weights (slab_cut.hpp, WorkWeight) of the particles,
    /// gathered at each rebuild from their owners (the first cut, with no list before it, is
    /// the count one). The same on every rank.
    void set_balance(schema::SlabBalance balance) noexcept { m_balance = balance; }
    /// With the work balance: the last faces are kept while the largest slab's weight stays
    /// within `tolerance` above the mean (slab_imbalance; scene key
    /// `decomposition.tolerance`); 0 (this class's default) cuts anew at every rebuild.
    void set_tolerance(double tolerance) noexcept { m_tolerance = tolerance; }
    /// Whether to time the step's phases (times(); off by default).
    void set_timed(bool on) noexcept { m_timed = on; }

    /// The stop request of all ranks (set after the exchange of the step that saw one):
    /// give it to Simulation::set_stop_flag.
    [[nodiscard]] const std::atomic<bool>& stop_flag() const noexcept { return m_stop_all; }
    [[nodiscard]] int rank() const noexcept { return m_rank; }
    [[nodiscard]] int ranks() const noexcept { return m_size; }
    /// (bytes_sent includes the ghost exchange's)
    [[nodiscard]] MpiDomainStats stats() const noexcept;
    /// The slab boundaries of the last rebuild (m, R − 1 values).
    [[nodiscard]] const std::vector<double>& boundaries() const noexcept { return m_bounds; }
    /// For tests: false leaves each rank's records where they are at a rebuild, so a pair or
    /// particle that changes owner starts from an empty history (a lost contact).
    void set_move_records(bool on) noexcept { m_move_records = on; }
    /// For tests: collect() leaves out the pair records of rank `rank` (−1: none), so that a
    /// checkpoint lacks that rank's pair contacts.
    void set_drop_collected_pairs(int rank) noexcept { m_drop_collected = rank; }
    /// For tests: at a rebuild, the state of a particle that changes owner does not reach its
    /// new owner (which goes on from its stale copy).
    void set_drop_migrants(bool on) noexcept { m_drop_migrants = on; }
    /// For tests: check_stability() names the failing particle with this rank's copy of its
    /// position and speed instead of its owner's (a stale copy on the other ranks, NaN on a
    /// rank whose arrays lack it).
    void set_local_guard_values(bool on) noexcept { m_local_guard_values = on; }
    /// For tests: after each rebuild, this rank's rows of the particles outside its list region
    /// (the stale copies, which nothing may read: the output reads the gathered state) get
    /// x = (1, 1, 1) km and a NaN v and ω.
    void set_poison_stale(bool on) noexcept { m_poison_stale = on; }
    /// For tests: a rebuild that keeps the faces gathers every particle's z and finds the owners
    /// and regions from it, as a rebuild that cuts new faces does, instead of keep_faces (the
    /// same owners, regions and states: the two runs are compared).
    void set_gather_kept(bool on) noexcept { m_gather_kept = on; }
    /// For tests: GhostExchange::set_drop_forward, set_drop_reverse.
    void set_drop_forward(bool on) noexcept { m_ghosts.set_drop_forward(on); }
    void set_drop_reverse(bool on) noexcept { m_ghosts.set_drop_reverse(on); }

private:
    /// A pair contact's record named by its particles' ids, first < second, oriented from
    /// first to second (mpi_records.cpp).
    struct PairRecord {
        std::uint32_t first;
        std::uint32_t second;
        TrackedContact record;
    };
    void move_wall_records(const DomainView& view);
    /// The work weights of the particles this rank owns, in id order (mpi_work_weights.cpp).
    [[nodiscard]] std::vector<double> own_work_weights(const DomainView& view) const;
    /// Whether the last rebuild's faces still hold: the largest slab's work weight (each
    /// particle at its new z) within the tolerance above the mean, from each rank's sums per
    /// slab added in rank order (no weight travels). `failing`: this rank's count of failing
    /// particles (own_z) in, the run's out (the same sum).
    [[nodiscard]] bool faces_hold(std::span<const double> own_weights, double& failing);
    /// The z of the particles this rank owns into m_z (NaN for one the guard stops at: a
    /// non-finite state or outside the drum); returns how many fail (mpi_faces_kept.cpp).
    [[nodiscard]] double own_z(const DomainView& view);
    /// A rebuild that keeps the last faces: the owners that change sent to every rank, each
    /// rank's region's states from their owners by id, no z of every particle
    /// (mpi_faces_kept.cpp).
    void keep_faces(const DomainView& view);
    /// The work weights of every particle onto every rank.
    void gather_work_weights(const std::vector<double>& own_weights);
    /// This rank's work counts of the new list (m_work).
    void count_work(const DomainView& view);
    /// The rebuild before the re-sort (mpi_migrate.cpp): every particle's z by id into m_z,
    /// false where one is not finite (the guard stops there); the slabs, owners and regions;
    /// the state of each rank's region from the owners.
    bool gather_z(const DomainView& view);
    /// Particle i's z as a rebuild sends it: NaN where the guard would stop at it (a
    /// non-finite state, or outside the drum).
    [[nodiscard]] static double tested_z(const DomainView& view, std::size_t i) noexcept;
    /// (`new_faces` false: the last faces, a test's; set_gather_kept)
    void cut_slabs(const DomainView& view, bool new_faces = true);
    /// Every rank's list region in z (m_lo, m_hi) from the faces.
    void set_regions(const DomainView& view);
    void send_regions(const DomainView& view);
    [[nodiscard]] bool in_region(double z, std::size_t rank) const noexcept {
        return z >= m_lo[rank] && z <= m_hi[rank];
    }
    /// m_index from the particles' ids (kNotHeld for the ids the arrays lack).
    void index_by_id(const ParticleState& p);
    static constexpr std::uint32_t kNotHeld = 0xffffffffU;
    /// The particles of this rank's new region its arrays lack, appended (DomainView::append).
    void take_region(const DomainView& view);
    /// The lowest failing rank's error (`failure`: this rank's, or null), thrown on every rank.
    [[noreturn]] void rethrow_failure(const DomainView& view, std::exception_ptr failure);

    MPI_Comm m_comm;
    int m_rank = 0;
    int m_size = 1;
    const std::atomic<bool>* m_local_stop;
    std::atomic<bool> m_stop_all{false};
    bool m_move_records = true;
    bool m_drop_migrants = false;
    bool m_gather_kept = false;
    bool m_local_guard_values = false;
    bool m_compact = true;
    std::size_t m_count = 0; ///< the run's particles (the catalogue's)
    bool m_poison_stale = false;
    /// After the first rebuild (the masks exist; the list may have no pair: a sparse bed).
    bool m_divided = false;
    /// From a restore that kept this rank's region to the first rebuild: m_owner and m_owned
    /// are the restore's cut (restore_region), no masks yet.
    bool m_restored = false;
    bool m_restore_whole = false;
    int m_drop_collected = -1;
    std::vector<double> m_bounds;
    schema::SlabBalance m_balance = schema::SlabBalance::count;
    double m_tolerance = 0.0;
    std::vector<double> m_weight; ///< by id: gather_work_weights() (released by keep_faces)
    bool m_weighted = false;      ///< m_weight is this rebuild's
    struct {
        std::uint64_t particles, candidates, touching, walls;
    } m_work{};
    std::vector<int> m_owner;                     ///< by id
    std::vector<int> m_old_owner;                 ///< by id, as of the rebuild before
    std::vector<std::uint8_t> m_region;           ///< by particle index: list_region()
    std::vector<std::uint8_t> m_group;            ///< by particle index: sort_groups()
    std::vector<std::uint32_t> m_index;           ///< by id: the particle's index on this rank
    std::vector<double> m_z;                      ///< by id: z at the last rebuild
    std::vector<double> m_z_mine, m_z_all;        ///< gather_z's buffers (as m_weight)
    std::vector<double> m_lo, m_hi;               ///< by rank: its list region in z
    std::vector<std::vector<double>> m_out, m_in; ///< send_regions's buffers, by rank
    std::uint64_t m_rebuild_mark = 0;             ///< bytes_sent() as before_rebuild began
    double m_r_max = -1.0;                        ///< the largest radius (m); < 0: not yet known
    std::vector<PairRecord> m_received;           ///< hand_over(): the records other ranks sent
    std::vector<std::uint8_t> m_pair_mask;        ///< by pair, and one entry more
    std::vector<std::uint8_t> m_particle_mask;    ///< by particle index
    std::vector<std::uint32_t> m_pairs;           ///< the pairs this rank evaluates
    std::vector<std::uint32_t> m_owned;           ///< the particles this rank owns
    std::vector<std::uint32_t> m_inner;           ///< m_owned less m_ghosts.sent()
    bool m_ghosts_posted = false;                 ///< post_ghosts before after_drift
    bool m_forces_posted = false;                 ///< post_ghost_forces before exchange_forces
    std::vector<double> m_agreed;                 ///< agree(): 5 values a rank
    GhostExchange m_ghosts;
    MpiDomainStats m_stats;
    bool m_timed = false;
    DomainTimes m_times;
    std::function<void()> m_drain; ///< drain_events()
};

} // namespace drumbeat::sim
