#include "drumbeat/sim/simulation_checkpoint.hpp"

#include "checkpoint_records.hpp"
#include "checkpoint_rows.hpp"
#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <fmt/format.h>
#include <numeric>
#include <type_traits>

namespace drumbeat::sim {

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double));
static_assert(sizeof(PairIJ) == 2 * sizeof(std::uint32_t));

// (the vectors' own doubles: no copy of 3 N values beside the checkpoint's)
void put_vec3(schema::Checkpoint& cp, const std::string& name, std::span<const Vec3> v) {
    cp.put<double>(
        name, std::span<const double>(reinterpret_cast<const double*>(v.data()), 3 * v.size()), 3);
}

// The array `name` that collect_whole encoded, moved from `from` into `cp`.
void move_array(schema::Checkpoint& from, const std::string& name, schema::Checkpoint& cp) {
    const auto at = std::find_if(from.arrays.begin(), from.arrays.end(),
                                 [&](const schema::CheckpointArray& a) { return a.name == name; });
    if (at == from.arrays.end()) {
        throw InternalError(fmt::format("checkpoint: the collected array {} is missing", name));
    }
    cp.arrays.push_back(std::move(*at));
    from.arrays.erase(at);
}

std::vector<std::uint64_t> to_u64(std::span<const std::size_t> v) {
    return {v.begin(), v.end()};
}

} // namespace

schema::Checkpoint SimulationCheckpoint::capture(Simulation& sim) {
    schema::Checkpoint cp;
    capture(sim, cp);
    return cp;
}

void SimulationCheckpoint::capture(Simulation& sim, schema::Checkpoint& cp) {
    sim.flush_events();
    cp.time = sim.m_time;
    cp.step = sim.m_steps;
    // Under a domain: the particles' state onto rank 0 by id, and the run's records, forces
    // and sums from every rank (collective).
    Whole whole;
    const bool decomposed = sim.m_domain != nullptr;
    if (decomposed) {
        sim.gather_state(false);
        if (!collect_whole(sim, whole)) {
            return; // another rank writes it
        }
    }
    const std::vector<double> sums = decomposed ? whole.sums : local_sums(sim);
    // The clock and the drum.
    cp.put_value<double>("time", sim.m_time);
    cp.put_value<double>("time_origin", sim.m_time_origin);
    cp.put_value<double>("time_step", sim.m_dt);
    cp.put_value<std::uint64_t>("steps", sim.m_steps);
    cp.put_value<std::uint64_t>("steps_since_origin", sim.m_steps_since_origin);
    cp.put_value<std::uint64_t>("frames_written", sim.m_frames_written);
    cp.put_value<std::uint64_t>("sorts", sim.m_sorts);
    cp.put_value<std::uint8_t>("forces_ready", sim.m_forces_ready ? 1 : 0);
    cp.put_value<double>("drum_omega", sim.m_omega);
    cp.put_value<double>("drum_omega_target", sim.m_omega_target);
    cp.put_value<double>("drum_omega_start", sim.m_omega_start);
    cp.put_value<std::uint64_t>("sort_every_rebuilds", sim.m_options.sort_every_rebuilds);
    cp.put_value<std::uint8_t>("balance_by_time", sim.m_options.balance_by_time ? 1 : 0);
    cp.drain();
    // The particles: one process in storage order; under a domain in id order (index = id),
    // the state gathered by id, the static values from the catalogue.
    if (decomposed) {
        put_particles_by_id(sim, whole, cp);
    } else {
        const ParticleState& p = sim.m_p;
        put_vec3(cp, "particle_position", p.x);
        cp.drain();
        put_vec3(cp, "particle_velocity", p.v);
        cp.drain();
        put_vec3(cp, "particle_angular_velocity", p.w);
        cp.drain();
        put_vec3(cp, "particle_force", p.f);
        cp.drain();
        put_vec3(cp, "particle_torque", p.t);
        cp.drain();
        cp.put<double>("particle_radius", p.radius);
        cp.drain();
        cp.put<double>("particle_mass", p.mass);
        cp.drain();
        cp.put<double>("particle_inv_mass", p.inv_mass);
        cp.drain();
        cp.put<double>("particle_inv_inertia", p.inv_inertia);
        cp.drain();
        cp.put<std::uint8_t>("particle_species", p.species);
        cp.drain();
        cp.put<std::uint32_t>("particle_id", p.id);
    }
    cp.drain();
    // The neighbour list as built (under a domain its arrays encoded as collected).
    const NeighbourList& nl = decomposed ? *whole.neighbours : sim.m_neighbours;
    if (decomposed) {
        move_array(whole.arrays, "neighbour_pairs", cp);
        move_array(whole.arrays, "neighbour_build_position", cp);
    } else {
        cp.put<std::uint32_t>(
            "neighbour_pairs",
            std::span<const std::uint32_t>(
                reinterpret_cast<const std::uint32_t*>(nl.m_pairs.data()), 2 * nl.m_pairs.size()),
            2);
        put_vec3(cp, "neighbour_build_position", nl.m_x_at_build);
    }
    cp.put_value<std::uint64_t>("neighbour_builds", nl.m_builds);
    cp.put_value<std::uint8_t>("neighbour_built", nl.m_built ? 1 : 0);
    cp.put_value<std::uint8_t>("neighbour_pairs_sorted", nl.m_pairs_sorted ? 1 : 0);
    cp.put_value<double>("neighbour_cell_size", nl.m_last_cell_size);
    cp.drain();
    // The partition.
    const Partition& part = decomposed ? whole.partition : sim.m_partition;
    cp.put_value<std::uint64_t>("threads", static_cast<std::uint64_t>(part.m_threads));
    cp.put<double>("partition_shares", part.m_shares);
    cp.put_value<std::uint8_t>("partition_equal_shares", part.m_equal_shares ? 1 : 0);
    cp.put<std::uint64_t>("partition_pairs", to_u64(part.m_pairs));
    cp.put<std::uint64_t>("partition_particles", to_u64(part.m_particles));
    std::vector<std::uint64_t> reach;
    for (const auto& [a, b] : part.m_reach) {
        reach.push_back(a);
        reach.push_back(b);
    }
    cp.put<std::uint64_t>("partition_reach", reach, 2);
    // The contacts (under a domain each array of `whole` released once in the checkpoint).
    const ContactStore& c = decomposed ? whole.contacts : sim.m_contacts;
    cp.put<std::int32_t>("contact_slot", c.slot);
    if (decomposed) {
        std::vector<std::int32_t>().swap(whole.contacts.slot);
    }
    cp.drain();
    cp.put_value<std::uint64_t>("contact_tables", c.tables.size());
    for (std::size_t t = 0; t < c.tables.size(); ++t) {
        const std::string name = fmt::format("contact_records_{}", t);
        if (decomposed) {
            move_array(whole.arrays, name, cp);
        } else {
            put_pair_records(cp, name, c.tables[t].records);
        }
        cp.put<std::uint32_t>(fmt::format("contact_released_{}", t), c.tables[t].released);
        cp.drain();
    }
    if (decomposed) {
        move_array(whole.arrays, "wall_records", cp);
        move_array(whole.arrays, "wall_active", cp);
    } else {
        put_wall_records(cp, "wall_records", c.walls);
        cp.put<std::uint8_t>("wall_active", c.walls.active);
    }
    cp.drain();
    // The accounts.
    cp.put<double>("ledger_sums", std::span<const double>(sums.data(), 7), 7);
    cp.put_value<std::uint64_t>("event_count", static_cast<std::uint64_t>(sums[7]));
    cp.put_value<std::uint64_t>("event_closed_count", static_cast<std::uint64_t>(sums[8]));
    cp.put_value<double>("event_energy", sums[9]);
    cp.put_value<double>("guard_energy_limit", sim.m_guard.m_energy_limit);
}

void SimulationCheckpoint::put_particles_by_id(const Simulation& sim, Whole& whole,
                                               schema::Checkpoint& cp) {
    const ParticleCatalogue& catalogue = sim.m_catalogue;
    const std::size_t n = catalogue.size();
    const GatheredState g = sim.gathered_state();
    if (g.x.size() != n || g.v.size() != n || g.w.size() != n) {
        throw InternalError("checkpoint: the gathered state does not hold every particle");
    }
    // One array of N at a time beside the checkpoint's copies; with a writer each goes into the
    // file before the next is made (Checkpoint::drain).
    put_vec3(cp, "particle_position", g.x);
    cp.drain();
    put_vec3(cp, "particle_velocity", g.v);
    cp.drain();
    put_vec3(cp, "particle_angular_velocity", g.w);
    cp.drain();
    move_array(whole.arrays, "particle_force", cp);
    move_array(whole.arrays, "particle_torque", cp);
    cp.drain();
    using Body = ParticleCatalogue::Body;
    cp.put<double>("particle_radius", catalogue.values(&Body::radius));
    cp.drain();
    cp.put<double>("particle_mass", catalogue.values(&Body::mass));
    cp.drain();
    cp.put<double>("particle_inv_mass", catalogue.values(&Body::inv_mass));
    cp.drain();
    cp.put<double>("particle_inv_inertia", catalogue.values(&Body::inv_inertia));
    cp.drain();
    cp.put<std::uint8_t>("particle_species", catalogue.species());
    std::vector<std::uint32_t> id(n);
    std::iota(id.begin(), id.end(), 0U);
    cp.put<std::uint32_t>("particle_id", id);
}

std::vector<schema::SparseRows> SimulationCheckpoint::sparse_arrays() {
    return {{"wall_records", "wall_active"}};
}

void SimulationCheckpoint::restore(Simulation& sim, const schema::Checkpoint& cp, int threads) {
    restore_state(sim, cp, threads, false);
}

void SimulationCheckpoint::restore_as_start(Simulation& sim, const schema::Checkpoint& cp,
                                            int threads) {
    const double omega = sim.m_omega_target; // the scene's speed
    restore_state(sim, cp, threads, true);   // a branch may run on another time step
    // As at the end of Simulation::settle().
    sim.m_time = sim.m_time_origin = 0;
    sim.m_steps_since_origin = 0;
    sim.m_frames_written = 0;
    // The drum goes on at the speed it had and reaches the scene's over drum.spin_up: a bed
    // saved while turning does not meet a drum that stopped.
    sim.m_omega_start = sim.m_omega;
    sim.m_ledger.restart();
    sim.m_contacts.restart_episodes(0.0);
    auto* sink = sim.m_events.sink();
    sim.m_events = EventCollector(sim.m_options.event_batch_size, sim.m_scene.output.event_ids);
    sim.m_events.set_sink(sink);
    sim.set_drum_omega(omega);
    sim.m_forces_ready = false;
}

void SimulationCheckpoint::add_particles(Simulation& sim, const schema::Checkpoint& cp) {
    const auto species = cp.get<std::uint8_t>("particle_species");
    const auto ids = get_rows<std::uint32_t>(cp, "particle_id", species.size());
    std::vector<int> species_of_id(species.size(), -1);
    for (std::size_t k = 0; k < ids.size(); ++k) {
        if (ids[k] >= species_of_id.size() || species_of_id[ids[k]] >= 0) {
            throw SchemaMismatch("checkpoint array particle_id is not a permutation");
        }
        species_of_id[ids[k]] = species[k];
    }
    for (const int s : species_of_id) {
        sim.catalogue_particle(s); // (no arrays: restore() builds them, a rank's region alone)
    }
}

int SimulationCheckpoint::saved_threads(const schema::Checkpoint& cp) {
    return static_cast<int>(cp.get_value<std::uint64_t>("threads"));
}

unsigned SimulationCheckpoint::saved_sort_every(const schema::Checkpoint& cp) {
    return static_cast<unsigned>(cp.get_value<std::uint64_t>("sort_every_rebuilds"));
}

std::vector<std::size_t> SimulationCheckpoint::species_counts(const schema::Checkpoint& cp,
                                                              std::size_t species) {
    std::vector<std::size_t> counts(species, 0);
    for (const std::uint8_t s : cp.get<std::uint8_t>("particle_species")) {
        if (s >= counts.size()) {
            counts.resize(s + 1, 0);
        }
        ++counts[s];
    }
    return counts;
}

} // namespace drumbeat::sim
