// SimulationCheckpoint::restore_state (simulation_checkpoint.hpp): a checkpoint's arrays into a
// Simulation, whole, or under a domain that divides the run at the restore (a rank of an MPI
// run: DomainHooks::restore_region) the rows of this rank's region alone, with the records of
// the pairs whose smaller id it owns and the wall records of its own particles.
#include "checkpoint_records.hpp"
#include "checkpoint_rows.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/simulation_checkpoint.hpp"

#include <algorithm>
#include <cstring>
#include <fmt/format.h>

namespace drumbeat::sim {

namespace {

constexpr std::uint32_t kDropped = 0xffffffffU;

/// A region's share of the checkpoint's pair list: its pairs (both particles kept, in the
/// list's order, relabelled to the kept rows) and, by pair, the record it keeps or null.
struct RegionPairs {
    std::vector<PairIJ> pairs;
    std::vector<std::vector<TrackedContact>> records; ///< by table, decoded
    std::vector<TrackedContact*> source;              ///< by kept pair
};

/// The table of each pair: thread t's range [bounds[t], bounds[t + 1]) (Partition::pair_bounds).
void check_bounds(std::span<const std::uint64_t> bounds, std::size_t tables, std::size_t pairs) {
    bool fine = bounds.size() == tables + 1 && bounds.front() == 0 && bounds.back() == pairs;
    for (std::size_t t = 0; fine && t < tables; ++t) {
        fine = bounds[t] <= bounds[t + 1];
    }
    if (!fine) {
        throw SchemaMismatch(fmt::format("checkpoint array partition_pairs: not the bounds of {} "
                                         "pairs among {} tables",
                                         pairs, tables));
    }
}

/// The particles' vector arrays of n rows (and the build positions where the list was built):
/// SchemaMismatch naming the first that is not.
void check_vec3_rows(const schema::Checkpoint& cp, std::size_t n, bool built) {
    for (const char* name : {"particle_position", "particle_velocity", "particle_angular_velocity",
                             "particle_force", "particle_torque", "neighbour_build_position"}) {
        const std::size_t want = std::string(name) == "neighbour_build_position" && !built ? 0 : n;
        const std::size_t rows = array_rows(cp, name, schema::CheckpointType::f64, 3);
        if (rows != want) {
            throw SchemaMismatch(fmt::format("checkpoint array {}: {} rows where {} are expected",
                                             name, rows, want));
        }
    }
}

/// Every slot within its table (the pair's range, check_bounds).
void check_slots(const schema::Checkpoint& cp, const RowView<PairIJ>& pairs,
                 const RowView<std::int32_t>& slot, std::span<const std::uint64_t> bounds) {
    for (std::size_t t = 0; t + 1 < bounds.size(); ++t) {
        const std::string name = fmt::format("contact_records_{}", t);
        const std::size_t records = pair_record_rows(cp, name);
        for (std::size_t k = bounds[t]; k < bounds[t + 1] && k < pairs.size(); ++k) {
            if (slot[k] >= 0 && static_cast<std::size_t>(slot[k]) >= records) {
                throw SchemaMismatch(fmt::format("checkpoint array contact_slot: pair {}'s slot "
                                                 "{} beyond the {} rows of {}",
                                                 k, slot[k], records, name));
            }
        }
    }
}

/// keep (by id) widened to both particles of every pair with a record whose smaller id this
/// rank owns (a pair in contact lies within the region; this makes sure of it).
void keep_partners(std::vector<std::uint8_t>& keep, std::span<const std::uint32_t> id,
                   const RowView<PairIJ>& pairs, const RowView<std::int32_t>& slot) {
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        const PairIJ q = pairs[k];
        if (q.i >= id.size() || q.j >= id.size()) {
            throw SchemaMismatch(fmt::format("checkpoint array neighbour_pairs: pair {} names a "
                                             "particle beyond the {} rows",
                                             k, id.size()));
        }
        const std::uint32_t a = id[q.i];
        const std::uint32_t b = id[q.j];
        if (slot[k] >= 0 && keep[std::min(a, b)] == DomainHooks::kRestoreOwned) {
            keep[a] = std::max(keep[a], DomainHooks::kRestoreHeld);
            keep[b] = std::max(keep[b], DomainHooks::kRestoreHeld);
        }
    }
}

RegionPairs region_pairs(const schema::Checkpoint& cp, std::span<const std::uint8_t> keep,
                         std::span<const std::uint32_t> id, std::span<const std::uint32_t> rows,
                         const RowView<PairIJ>& pairs, const RowView<std::int32_t>& slot,
                         std::span<const std::uint64_t> bounds) {
    std::vector<std::uint32_t> relabel(id.size(), kDropped);
    for (std::size_t k = 0; k < rows.size(); ++k) {
        relabel[rows[k]] = static_cast<std::uint32_t>(k);
    }
    const std::size_t tables = bounds.size() - 1;
    RegionPairs out;
    std::vector<std::vector<std::uint32_t>> wanted(tables); // by table: the slots kept
    std::vector<std::vector<std::size_t>> at(tables);       // by table: their kept pairs
    std::size_t t = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        while (k >= bounds[t + 1]) {
            ++t;
        }
        const PairIJ q = pairs[k];
        const std::uint32_t i = relabel[q.i];
        const std::uint32_t j = relabel[q.j];
        if (i == kDropped || j == kDropped) {
            continue;
        }
        const std::uint32_t a = id[q.i];
        const std::uint32_t b = id[q.j];
        if (slot[k] >= 0 && keep[std::min(a, b)] == DomainHooks::kRestoreOwned) {
            wanted[t].push_back(static_cast<std::uint32_t>(slot[k]));
            at[t].push_back(out.pairs.size());
        }
        out.pairs.push_back({i, j}); // (rows ascending: the order and orientation stay)
    }
    out.records.resize(tables);
    out.source.assign(out.pairs.size(), nullptr);
    for (std::size_t u = 0; u < tables; ++u) {
        out.records[u] = get_pair_records(cp, fmt::format("contact_records_{}", u), wanted[u]);
        for (std::size_t m = 0; m < at[u].size(); ++m) {
            out.source[at[u][m]] = &out.records[u][m];
        }
    }
    return out;
}

} // namespace

// The running sums, counts, clock and drum of the checkpoint (restore_state's last part).
void SimulationCheckpoint::restore_counts(Simulation& sim, const schema::Checkpoint& cp,
                                          std::span<const double> ledger) {
    EnergyLedger& l = sim.m_ledger;
    l.dissipated = {ledger[0], ledger[1], ledger[2]};
    l.drive_work = ledger[3];
    l.residual = ledger[4];
    l.elastic = ledger[5];
    l.drum_torque = ledger[6];
    sim.m_events.m_count = cp.get_value<std::uint64_t>("event_count");
    sim.m_events.m_closed = cp.get_value<std::uint64_t>("event_closed_count");
    sim.m_events.m_energy = cp.get_value<double>("event_energy");
    sim.m_guard.m_energy_limit = cp.get_value<double>("guard_energy_limit");

    sim.m_time = cp.get_value<double>("time");
    sim.m_time_origin = cp.get_value<double>("time_origin");
    sim.m_steps = cp.get_value<std::uint64_t>("steps");
    sim.m_steps_since_origin = cp.get_value<std::uint64_t>("steps_since_origin");
    sim.m_frames_written = cp.get_value<std::uint64_t>("frames_written");
    sim.m_sorts = cp.get_value<std::uint64_t>("sorts");
    sim.m_forces_ready = cp.get_value<std::uint8_t>("forces_ready") != 0;
    sim.m_next_stale_agreed = false; // the next drift tests, and the ranks reduce its answer
    sim.m_omega = cp.get_value<double>("drum_omega");
    sim.m_omega_target = cp.get_value<double>("drum_omega_target");
    // (absent in the checkpoints of older files: their runs spun up from rest)
    sim.m_omega_start = cp.has("drum_omega_start") ? cp.get_value<double>("drum_omega_start") : 0.0;
    sim.m_options.sort_every_rebuilds =
        static_cast<unsigned>(cp.get_value<std::uint64_t>("sort_every_rebuilds"));
    if (sim.m_domain != nullptr && !sim.m_domain->holds_run_totals()) {
        // The run's sums are one rank's; the others add their own from zero.
        l.dissipated = {};
        l.drive_work = l.residual = l.elastic = l.drum_torque = 0.0;
        sim.m_events.m_count = sim.m_events.m_closed = 0;
        sim.m_events.m_energy = 0.0;
    }
}

bool SimulationCheckpoint::read_by_rows(const std::string& name) {
    for (const char* rows : {"particle_velocity", "particle_angular_velocity", "particle_force",
                             "particle_torque", "neighbour_build_position"}) {
        if (name == rows) {
            return true;
        }
    }
    return name.starts_with("contact_records_");
}

void SimulationCheckpoint::restore_state(Simulation& sim, const schema::Checkpoint& cp, int threads,
                                         bool any_step) {
    const std::size_t n = sim.size();
    const double dt = cp.get_value<double>("time_step");
    if (!any_step && dt != sim.m_dt) {
        throw SchemaMismatch(fmt::format("checkpoint array time_step: {} s where the scene gives "
                                         "{} s",
                                         dt, sim.m_dt));
    }
    // Read everything first: a checkpoint that does not fit changes nothing. The static arrays
    // of every row make the catalogue.
    auto id = get_rows<std::uint32_t>(cp, "particle_id", n);
    auto species = get_rows<std::uint8_t>(cp, "particle_species", n);
    auto radius = get_rows<double>(cp, "particle_radius", n);
    auto mass = get_rows<double>(cp, "particle_mass", n);
    auto inv_mass = get_rows<double>(cp, "particle_inv_mass", n);
    auto inv_inertia = get_rows<double>(cp, "particle_inv_inertia", n);
    ParticleCatalogue catalogue;
    catalogue.assign(id, species, radius, mass, inv_mass, inv_inertia);
    // (read in place: a rank keeps its region's pairs alone)
    const std::size_t n_pairs = cp.array("neighbour_pairs", schema::CheckpointType::u32, 2).rows();
    const auto pairs = RowView<PairIJ>::of<std::uint32_t>(cp, "neighbour_pairs", 2, n_pairs);
    const auto slot = RowView<std::int32_t>::of<std::int32_t>(cp, "contact_slot", 1, n_pairs);
    const auto saved_threads = static_cast<int>(cp.get_value<std::uint64_t>("threads"));
    const auto tables = cp.get_value<std::uint64_t>("contact_tables");
    if (saved_threads < 1 || tables != static_cast<std::uint64_t>(saved_threads)) {
        throw SchemaMismatch(
            fmt::format("checkpoint: {} contact tables for {} threads", tables, saved_threads));
    }
    const auto part_pairs = cp.get<std::uint64_t>("partition_pairs");

    // The rows this process keeps: every row, or (a domain that divides the run here) those
    // of its region, ascending.
    std::vector<std::uint8_t> keep; // by id
    if (sim.m_domain != nullptr) {
        std::vector<double> z(n);
        const auto x = RowView<Vec3Row>::of<double>(cp, "particle_position", 3, n);
        for (std::size_t k = 0; k < n; ++k) {
            z[id[k]] = x[k].v[2];
        }
        // (the domain takes the restore's cut now, before the last checks: a restore that
        // fails stops a run on ranks, as it fails alike on every rank)
        keep = sim.m_domain->restore_region(z, catalogue, sim.m_neighbours.skin());
    }
    const bool region = !keep.empty();
    auto wall_active = get_rows<std::uint8_t>(cp, "wall_active", n);
    const auto wall_rows = wall_record_rows(cp, "wall_records");
    if (wall_rows != n) {
        throw SchemaMismatch(fmt::format("checkpoint array wall_records: {} rows where {} are "
                                         "expected",
                                         wall_rows, n));
    }
    const auto ledger = cp.get<double>("ledger_sums", 7);
    const auto reach = cp.get<std::uint64_t>("partition_reach", 2);
    const auto part_particles = cp.get<std::uint64_t>("partition_particles");
    const auto shares = cp.get<double>("partition_shares");
    if (ledger.size() != 7 || reach.size() != 2 * tables || shares.size() != tables) {
        throw SchemaMismatch("checkpoint: ledger_sums, partition_reach or partition_shares "
                             "of the wrong size");
    }
    const bool built = cp.get_value<std::uint8_t>("neighbour_built") != 0;
    check_vec3_rows(cp, n, built);
    std::vector<std::uint32_t> rows;
    std::optional<RegionPairs> kept;
    if (region) {
        check_bounds(part_pairs, tables, pairs.size());
        check_slots(cp, pairs, slot, part_pairs);
        keep_partners(keep, id, pairs, slot);
        for (std::size_t k = 0; k < n; ++k) {
            if (keep[id[k]] != 0) {
                rows.push_back(static_cast<std::uint32_t>(k));
            }
        }
    }
    ParticleState p; // (the static arrays first: the whole ones released before the rest is read)
    p.radius = pick_rows(std::move(radius), rows);
    p.mass = pick_rows(std::move(mass), rows);
    p.inv_mass = pick_rows(std::move(inv_mass), rows);
    p.inv_inertia = pick_rows(std::move(inv_inertia), rows);
    p.species = pick_rows(std::move(species), rows);
    if (region) {
        kept.emplace(region_pairs(cp, keep, id, rows, pairs, slot, part_pairs));
    }
    p.x = get_vec3(cp, "particle_position", n, rows);
    p.v = get_vec3(cp, "particle_velocity", n, rows);
    p.w = get_vec3(cp, "particle_angular_velocity", n, rows);
    p.f = get_vec3(cp, "particle_force", n, rows);
    p.t = get_vec3(cp, "particle_torque", n, rows);
    auto x_build =
        get_vec3(cp, "neighbour_build_position", built ? n : 0,
                 built ? std::span<const std::uint32_t>(rows) : std::span<const std::uint32_t>());
    std::vector<ContactTable> contact_tables(tables);
    if (!region) {
        for (std::size_t t = 0; t < tables; ++t) {
            contact_tables[t].records = get_pair_records(cp, fmt::format("contact_records_{}", t));
            contact_tables[t].released =
                cp.get<std::uint32_t>(fmt::format("contact_released_{}", t));
        }
    }
    // Everything fits: the records of the open wall contacts (under a region those of this
    // rank's own particles, the rows cut to the region's).
    if (region) {
        for (std::size_t k = 0; k < n; ++k) {
            wall_active[k] = keep[id[k]] == DomainHooks::kRestoreOwned ? wall_active[k] : 0;
        }
    }
    WallContactStore walls;
    get_wall_records(cp, "wall_records", wall_active, walls);
    if (region) {
        walls.keep(rows);
    }
    p.id = pick_rows(std::move(id), rows);

    sim.m_catalogue = std::move(catalogue);
    sim.m_p = std::move(p);
    NeighbourList& nl = sim.m_neighbours;
    nl.set_threads(saved_threads);
    nl.m_pairs = region ? std::move(kept->pairs) : pairs.pick();
    nl.m_x_at_build = std::move(x_build);
    nl.m_builds = cp.get_value<std::uint64_t>("neighbour_builds");
    nl.m_built = built;
    nl.m_pairs_sorted = cp.get_value<std::uint8_t>("neighbour_pairs_sorted") != 0;
    nl.m_last_cell_size = cp.get_value<double>("neighbour_cell_size");
    nl.m_previous.clear();
    nl.m_previous_index.clear();

    Partition& part = sim.m_partition;
    part.m_threads = saved_threads;
    part.m_shares = shares;
    part.m_equal_shares = cp.get_value<std::uint8_t>("partition_equal_shares") != 0;
    part.m_pairs.assign(part_pairs.begin(), part_pairs.end());
    part.m_particles.assign(part_particles.begin(), part_particles.end());
    part.m_reach.clear();
    for (std::size_t t = 0; t < tables; ++t) {
        part.m_reach.emplace_back(reach[2 * t], reach[2 * t + 1]);
    }
    sim.m_accounts.assign(tables, ForceAccount{});

    ContactStore& c = sim.m_contacts;
    c.walls = std::move(walls);
    if (region) { // the region's records in tables of its own list (a new split of its pairs)
        c.pack(kept->source, part, nl.m_pairs, sim.m_p.size());
        kept.reset();
    } else {
        c.slot = slot.pick();
        c.tables = std::move(contact_tables);
    }
    restore_counts(sim, cp, ledger);
    if (region) {
        sim.m_domain->restored(sim.domain_view());
    }
    if (threads > 0 && threads != saved_threads) {
        sim.set_threads(threads);
    }
}

} // namespace drumbeat::sim
