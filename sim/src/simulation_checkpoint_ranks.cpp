// SimulationCheckpoint under a domain (simulation_checkpoint.hpp): every rank's share of the
// contact records, forces and running sums collected into the layout of one process on one
// thread.
#include "checkpoint_records.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/simulation_checkpoint.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <string>

namespace drumbeat::sim {

std::vector<double> SimulationCheckpoint::local_sums(const Simulation& sim) {
    const EnergyLedger& l = sim.m_ledger;
    return {l.dissipated.normal,
            l.dissipated.tangential,
            l.dissipated.rolling,
            l.drive_work,
            l.residual,
            l.elastic,
            l.drum_torque,
            static_cast<double>(sim.m_events.m_count),
            static_cast<double>(sim.m_events.m_closed),
            sim.m_events.m_energy};
}

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double));
static_assert(sizeof(PairIJ) == 2 * sizeof(std::uint32_t));

// The vector emptied and its memory returned (`v = {}` would keep the capacity).
template <class T>
void release(std::vector<T>& v) {
    std::vector<T>().swap(v);
}

// The share's pair records sorted by their pairs' ids in place (the order of the whole list,
// whose pairs are sorted), and those pairs in that order; the share's pairs released. A pair
// named twice (by two ranks) is refused.
std::vector<PairIJ> order_pair_records(RankShare& share) {
    const std::size_t records = share.pair_records.size();
    if (share.pairs.size() != 2 * records) {
        throw InternalError("checkpoint: the ranks' pairs and pair records do not match");
    }
    std::vector<PairIJ> named(records);
    for (std::size_t m = 0; m < records; ++m) {
        named[m] = {share.pairs[2 * m], share.pairs[2 * m + 1]};
    }
    release(share.pairs);
    std::vector<std::size_t> order(records);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return named[a] < named[b]; });
    std::vector<PairIJ> sorted(records);
    for (std::size_t m = 0; m < records; ++m) {
        sorted[m] = named[order[m]];
        if (m > 0 && sorted[m] == sorted[m - 1]) {
            throw InternalError("checkpoint: a pair record from two ranks");
        }
    }
    // record m := old record order[m], cycle by cycle (order[m] = m marks one placed)
    auto& r = share.pair_records;
    for (std::size_t start = 0; start < records; ++start) {
        if (order[start] == start) {
            continue;
        }
        TrackedContact held = std::move(r[start]);
        std::size_t m = start;
        for (;;) {
            const std::size_t from = order[m];
            order[m] = m;
            if (from == start) {
                r[m] = std::move(held);
                break;
            }
            r[m] = std::move(r[from]);
            m = from;
        }
    }
    return sorted;
}

// `rows` (of the particles `ids`) encoded as the checkpoint's array `name` of n rows by id,
// then released.
void put_by_id(schema::Checkpoint& cp, const std::string& name, std::span<const std::uint32_t> ids,
               std::vector<Vec3>& rows, std::size_t n) {
    if (rows.size() != ids.size()) {
        throw InternalError("checkpoint: the ranks' " + name + " rows do not add up");
    }
    cp.arrays.push_back({name, schema::CheckpointType::f64, 3, {}, false, {}, 0});
    auto& bytes = cp.arrays.back().bytes;
    bytes.assign(n * sizeof(Vec3), 0); // (+0.0: a particle no rank named)
    for (std::size_t m = 0; m < ids.size(); ++m) {
        std::memcpy(bytes.data() + ids[m] * sizeof(Vec3), rows[m].data(), sizeof(Vec3));
    }
    release(rows);
}

} // namespace

// Each rank names its own pairs and particles by id from its own rows (those are current); the
// collecting rank lays everything out by id (index = id), so that nothing reads its rows of
// other ranks' particles. Before the domain's first rebuild (no masks) after a start every rank
// holds every record and every particle current: the rank that holds the run's totals gives
// them all; after a restore that kept each rank's region, each gives its own.
bool SimulationCheckpoint::collect_whole(Simulation& sim, Whole& whole) {
    DomainHooks& domain = *sim.m_domain;
    const std::uint8_t* pair_mask = domain.pair_mask();
    const std::uint8_t* particle_mask = domain.particle_mask();
    bool all = domain.holds_run_totals();
    // From a restore that kept each rank's region to the first rebuild: a rank holds the
    // records of its own pairs alone, and owns owned_particles().
    std::vector<std::uint8_t> owned;
    if (particle_mask == nullptr && domain.owns_part()) {
        all = true; // (the pairs' records)
        owned.assign(sim.m_p.size(), 0);
        for (const std::uint32_t i : domain.owned_particles()) {
            owned[i] = 1;
        }
        particle_mask = owned.data();
    }
    const ContactStore& c = sim.m_contacts;
    const Partition& part = sim.m_partition;
    const ParticleState& p = sim.m_p;
    RankShare share;
    for (std::size_t t = 0; t < c.tables.size(); ++t) {
        for (std::size_t k = part.pair_begin(t); k < part.pair_end(t); ++k) {
            const std::int32_t s = c.slot[k];
            if (s >= 0 && (pair_mask != nullptr ? pair_mask[k] != 0 : all)) {
                // named by ids, oriented from the smaller (the ranks' index orders differ)
                const auto [i, j] = sim.m_neighbours.pairs()[k];
                TrackedContact record = c.tables[t].records[static_cast<std::size_t>(s)];
                if (p.id[i] > p.id[j]) {
                    ContactStore::flip(record);
                }
                share.pairs.push_back(std::min(p.id[i], p.id[j]));
                share.pairs.push_back(std::max(p.id[i], p.id[j]));
                share.pair_records.push_back(record);
            }
        }
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (particle_mask != nullptr ? particle_mask[i] != 0 : all) {
            share.particles.push_back(p.id[i]);
            share.wall_active.push_back(c.walls.active[i]);
            if (c.walls.active[i] != 0) {
                auto& walls = share.walls.emplace_back();
                for (std::size_t w = 0; w < kWallCount; ++w) {
                    const TrackedWallContact* found = c.walls.find(i, w);
                    walls[w] = found != nullptr ? *found : TrackedWallContact{};
                }
            }
            share.force.push_back(p.f[i]);
            share.torque.push_back(p.t[i]);
            if (sim.m_neighbours.m_built) {
                share.build_position.push_back(sim.m_neighbours.m_x_at_build[i]);
            }
        }
    }
    share.sums = local_sums(sim);
    if (!domain.collect(share)) {
        return false;
    }
    const ParticleCatalogue& catalogue = sim.m_catalogue;
    const std::size_t n = catalogue.size(); // the run's particles, by id
    if (share.particles.size() != n) {
        throw InternalError("checkpoint: the ranks' particles do not add up to the run's");
    }
    for (const std::uint32_t id : share.particles) {
        if (id >= n) {
            throw InternalError("checkpoint: a rank named a particle id out of range");
        }
    }
    // Each part of the share is consumed in turn and released at once, its result encoded as
    // the checkpoint's array where it has one: the collecting rank never holds the run's
    // records, forces or list twice.
    const std::vector<PairIJ> record_pairs = order_pair_records(share);
    put_pair_records(whole.arrays, "contact_records_0", share.pair_records);
    release(share.pair_records);
    put_by_id(whole.arrays, "particle_force", share.particles, share.force, n);
    put_by_id(whole.arrays, "particle_torque", share.particles, share.torque, n);
    whole.contacts.walls.reset(n);
    std::size_t row = 0; // of share.walls
    for (std::size_t m = 0; m < share.particles.size(); ++m) {
        if (share.wall_active[m] != 0) {
            if (row >= share.walls.size()) {
                throw InternalError("checkpoint: fewer wall records than open wall contacts");
            }
            for (std::size_t w = 0; w < kWallCount; ++w) {
                if ((share.wall_active[m] & (1U << w)) != 0) {
                    whole.contacts.walls.put(share.particles[m], w, share.walls[row][w]);
                }
            }
            ++row;
        }
    }
    release(share.walls);
    release(share.wall_active);
    put_wall_records(whole.arrays, "wall_records", whole.contacts.walls);
    whole.arrays.put<std::uint8_t>("wall_active", whole.contacts.walls.active);
    whole.contacts.walls = WallContactStore{};
    // The whole list of the build's positions by id (the same function of the same positions as
    // one process's build in id order), its count of builds the run's. The build positions are
    // the owners'.
    const NeighbourList& mine = sim.m_neighbours;
    NeighbourList list(mine.skin());
    if (mine.m_built) {
        if (share.build_position.size() != n) {
            throw InternalError("checkpoint: the ranks' build positions do not add up");
        }
        std::vector<Vec3> x_build(n);
        for (std::size_t m = 0; m < n; ++m) {
            x_build[share.particles[m]] = share.build_position[m];
        }
        release(share.build_position);
        list.build(x_build, catalogue.values(&ParticleCatalogue::Body::radius));
        list.m_builds = mine.m_builds;
    }
    release(share.particles);
    // Its pairs and build positions kept, the build's scratch released with the rest.
    std::vector<PairIJ> pairs = std::move(list.m_pairs);
    std::vector<Vec3> x_at_build = std::move(list.m_x_at_build);
    whole.neighbours.emplace(mine.skin());
    whole.neighbours->m_builds = list.m_builds;
    whole.neighbours->m_built = list.m_built;
    whole.neighbours->m_pairs_sorted = list.m_pairs_sorted;
    whole.neighbours->m_last_cell_size = list.m_last_cell_size;
    list = NeighbourList(mine.skin());
    // One table, its records in pair order (ids, oriented from the smaller: as sent).
    whole.contacts.slot.assign(pairs.size(), -1);
    whole.contacts.tables.assign(1, ContactTable{});
    std::size_t k = 0; // both sorted: each record's pair at or after the last one's
    for (std::size_t m = 0; m < record_pairs.size(); ++m) {
        const auto* at =
            std::lower_bound(pairs.data() + k, pairs.data() + pairs.size(), record_pairs[m]);
        if (at == pairs.data() + pairs.size() || !(*at == record_pairs[m])) {
            throw InternalError("checkpoint: a pair record out of the neighbour list");
        }
        k = static_cast<std::size_t>(at - pairs.data());
        whole.contacts.slot[k] = static_cast<std::int32_t>(m);
    }
    whole.partition.set_threads(1);
    whole.partition.split(whole.contacts.slot, n);
    whole.partition.find_reach(0, pairs, n);
    whole.arrays.put<std::uint32_t>(
        "neighbour_pairs",
        std::span<const std::uint32_t>(reinterpret_cast<const std::uint32_t*>(pairs.data()),
                                       2 * pairs.size()),
        2);
    whole.arrays.put<double>(
        "neighbour_build_position",
        std::span<const double>(reinterpret_cast<const double*>(x_at_build.data()),
                                3 * x_at_build.size()),
        3);
    release(pairs);
    release(x_at_build);
    whole.sums = std::move(share.sums);
    return true;
}

} // namespace drumbeat::sim
