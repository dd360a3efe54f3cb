#pragma once
/// @file simulation_checkpoint.hpp
/// Saves a Simulation's full state into a schema::Checkpoint and restores it (docs/HDF5_LAYOUT.md
/// "Checkpoints", docs/ARCHITECTURE.md "Checkpoints").
///
/// What is saved is everything a step reads that is not rebuilt from the scene: the particle
/// arrays in float64 and in their storage order (which the Morton re-sort changes), the ids,
/// the forces of the last sample; the neighbour list as built (pairs, positions of the build,
/// build count, whether sorted); the partition of the pair list and particles among the
/// threads; the contact records (histories and open episodes) in their tables and slots, and
/// the wall records; the clock, the drum's speed, the output and sort counters; the ledger's
/// running sums, the event collector's counts and the guard's energy bound. The engine has no
/// random state after the fill. A run restored with restore() from the checkpoint of a step
/// goes on exactly as the run that took it: on one thread, or on the saved thread count with
/// fixed shares, bit for bit.
///
/// Under a domain (domain_hooks.hpp, docs/MPI.md) capture() is collective: the particles' state
/// is gathered by id onto rank 0 (Simulation::gather_state), and every rank's contact records,
/// forces and running sums are collected onto one rank, which gets the checkpoint a single
/// process on one thread with that state in id order would write (index = id: the particles,
/// the neighbour list built on the owners' build positions, one contact table with the pair
/// records in pair order, the wall records); no rank's own arrays are read for another rank's
/// particles. The others get one without arrays. restore() on a rank keeps the rows of its region
/// of the first cut (DomainHooks::restore_region: its particles, the records of the pairs whose
/// smaller id it owns, the wall records of its own particles; every rank reads the whole
/// checkpoint), or the whole state where the domain keeps every particle; the domain's first
/// rebuild then divides the run as every later one, and only the rank that holds_run_totals()
/// keeps the sums.
///
/// Contact records are kept field by field as f8 rows (30 values a pair record, 33 a wall
/// record: history, then episode), so a checkpoint does not depend on the records' layout in
/// memory.
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/sim/simulation.hpp"

#include <optional>

namespace drumbeat::sim {

class SimulationCheckpoint {
public:
    /// Hands pending events to the sink (so none is left in the collector), then saves the
    /// state after the last step. Under a domain: collective; the arrays only on the rank that
    /// collects (empty elsewhere).
    [[nodiscard]] static schema::Checkpoint capture(Simulation& sim);
    /// The same into `cp`, calling cp.drain() after each part: with a writer
    /// (RunFileWriter::begin_checkpoint) each part goes into the file as it is made, so that the
    /// checkpoint is never held whole (the arrays of the last part are left for
    /// write_checkpoint).
    static void capture(Simulation& sim, schema::Checkpoint& cp);

    /// Adds the checkpoint's particles to an empty `sim` in id order, each of its species, to
    /// the catalogue alone (Simulation::size() is then the run's, held() 0): restore() then
    /// builds every array. Instead of a fill.
    static void add_particles(Simulation& sim, const schema::Checkpoint& cp);

    /// Restores the state exactly. `sim` must be built from the scene of the run that saved it
    /// (the same particles added, the same time step): SchemaMismatch naming the array
    /// otherwise. The saved thread count is restored first; `threads` > 0 then changes it
    /// (Simulation::set_threads: the same physics, other rounding).
    static void restore(Simulation& sim, const schema::Checkpoint& cp, int threads = 0);

    /// restore(), then the clock starts again at t = 0 from that state, as after settling: the
    /// ledger's sums and the episodes restart, the event counts are zero, the drum speed is
    /// the scene's (spin-up applied from t = 0) and the forces are sampled again with the
    /// scene's contact properties. For a branch (drumbeat-sim --from).
    static void restore_as_start(Simulation& sim, const schema::Checkpoint& cp, int threads = 0);

    /// The arrays a reader of a checkpoint file may keep sparse (schema::read_checkpoint): the
    /// wall records, of the particles with an open wall contact alone; restore() reads them
    /// sparse or whole.
    [[nodiscard]] static std::vector<schema::SparseRows> sparse_arrays();

    /// The arrays a restore under a domain reads at its region's rows alone, so a reader may
    /// leave them in the file (schema::read_checkpoint's `deferred`): the particles' velocities,
    /// angular velocities, forces, torques and build positions, and the pair records. (The
    /// positions, the static arrays and the pair list are read whole: every rank cuts the first
    /// slabs from them.)
    [[nodiscard]] static bool read_by_rows(const std::string& name);

    /// The saved thread count and spatial-sort period (for a resume on the same settings).
    [[nodiscard]] static int saved_threads(const schema::Checkpoint& cp);
    [[nodiscard]] static unsigned saved_sort_every(const schema::Checkpoint& cp);
    /// Particles of each species in the checkpoint (for a branch's scene check).
    [[nodiscard]] static std::vector<std::size_t> species_counts(const schema::Checkpoint& cp,
                                                                 std::size_t species);

private:
    /// The run's contact records, forces and sums in the layout of one thread.
    struct Whole {
        /// The list one process would hold: every pair of the build's positions (a rank's list
        /// covers its slab and halo only); its pairs and build positions are in `arrays`.
        std::optional<NeighbourList> neighbours;
        ContactStore contacts; ///< the slots; its one table's records and the walls' in `arrays`
        Partition partition;
        /// Encoded as collected, each freed from its source at once, to be moved into the
        /// checkpoint in its order: particle_force, particle_torque, neighbour_pairs,
        /// neighbour_build_position, contact_records_0, wall_records, wall_active.
        schema::Checkpoint arrays;
        std::vector<double> sums; ///< the 7 ledger sums, then event count, closed, energy
    };
    /// Under a domain (collective): true on the rank that collected `whole`, whose rows are
    /// by id (index = id).
    static bool collect_whole(Simulation& sim, Whole& whole);
    /// Under a domain, on the collecting rank: the particle arrays in id order, the state from
    /// the gathered buffer (Simulation::gathered_state), the static values from the catalogue,
    /// the forces moved from `whole`.
    static void put_particles_by_id(const Simulation& sim, Whole& whole, schema::Checkpoint& cp);
    /// restore(); `any_step`: the checkpoint's time step need not be the scene's (a branch,
    /// which goes on with the scene's: no copy of the checkpoint with it replaced).
    static void restore_state(Simulation& sim, const schema::Checkpoint& cp, int threads,
                              bool any_step);
    /// restore_state's last part: the ledger's sums (`ledger`: the checkpoint's 7), the event
    /// counts, the guard's bound, the clock, the drum (simulation_checkpoint_restore.cpp).
    static void restore_counts(Simulation& sim, const schema::Checkpoint& cp,
                               std::span<const double> ledger);
    /// This process's sums, in Whole::sums's order.
    static std::vector<double> local_sums(const Simulation& sim);
};

} // namespace drumbeat::sim
