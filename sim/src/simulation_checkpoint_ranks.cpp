// SimulationCheckpoint under a domain (simulation_checkpoint.hpp): every rank's share of the
// contact records, forces and running sums collected into the layout of one process on one
// thread.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/simulation_checkpoint.hpp"

#include <algorithm>
#include <numeric>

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
    // The whole list of the build's positions by id (the same function of the same positions as
    // one process's build in id order), its count of builds the run's. The build positions are
    // the owners'.
    const NeighbourList& mine = sim.m_neighbours;
    whole.neighbours.emplace(mine.skin());
    NeighbourList& list = *whole.neighbours;
    if (mine.m_built) {
        if (share.build_position.size() != n) {
            throw InternalError("checkpoint: the ranks' build positions do not add up");
        }
        std::vector<Vec3> x_build(n);
        for (std::size_t m = 0; m < n; ++m) {
            x_build[share.particles[m]] = share.build_position[m];
        }
        list.build(x_build, catalogue.values(&ParticleCatalogue::Body::radius));
        list.m_builds = mine.m_builds;
    }
    const auto pairs = list.pairs();
    // One table, the records in pair order (ids, oriented from the smaller: as sent).
    const std::size_t records_in = share.pair_records.size();
    std::vector<std::size_t> by_pair(records_in);
    for (std::size_t m = 0; m < records_in; ++m) {
        const PairIJ q{share.pairs[2 * m], share.pairs[2 * m + 1]};
        const auto* at = std::lower_bound(pairs.data(), pairs.data() + pairs.size(), q);
        if (at == pairs.data() + pairs.size() || !(*at == q)) {
            throw InternalError("checkpoint: a pair record out of the neighbour list");
        }
        by_pair[m] = static_cast<std::size_t>(at - pairs.data());
    }
    std::vector<std::size_t> order(records_in);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return by_pair[a] < by_pair[b]; });
    whole.contacts.slot.assign(pairs.size(), -1);
    whole.contacts.tables.assign(1, ContactTable{});
    auto& records = whole.contacts.tables[0].records;
    for (const std::size_t m : order) {
        const std::size_t k = by_pair[m];
        if (whole.contacts.slot[k] >= 0) {
            throw InternalError("checkpoint: a pair record from two ranks");
        }
        whole.contacts.slot[k] = static_cast<std::int32_t>(records.size());
        records.push_back(share.pair_records[m]);
    }
    whole.contacts.walls.reset(n);
    whole.force.assign(n, Vec3::Zero());
    whole.torque.assign(n, Vec3::Zero());
    std::size_t row = 0; // of share.walls
    for (std::size_t m = 0; m < share.particles.size(); ++m) {
        const std::uint32_t id = share.particles[m];
        if (share.wall_active[m] != 0) {
            if (row >= share.walls.size()) {
                throw InternalError("checkpoint: fewer wall records than open wall contacts");
            }
            for (std::size_t w = 0; w < kWallCount; ++w) {
                if ((share.wall_active[m] & (1U << w)) != 0) {
                    whole.contacts.walls.put(id, w, share.walls[row][w]);
                }
            }
            ++row;
        }
        whole.force[id] = share.force[m];
        whole.torque[id] = share.torque[m];
    }
    whole.partition.set_threads(1);
    whole.partition.split(whole.contacts.slot, n);
    whole.partition.find_reach(0, pairs, n);
    whole.sums = std::move(share.sums);
    return true;
}

} // namespace drumbeat::sim
