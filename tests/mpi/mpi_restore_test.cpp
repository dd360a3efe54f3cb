// A restore from a checkpoint on ranks keeps each rank's region of the first cut alone
// (DomainHooks::restore_region): the first and last ranks hold fewer particles than the run
// right after the restore, and the run goes on as one process's from the same checkpoint. The
// checkpoint is one process's (storage order, its contact records in one table), taken from the
// sheared bed of the tiny drum (sheared_bed.hpp) so that particles cross the faces of the cut
// and their pairs' records change rank at the first rebuild. After 300 more steps on ranks and
// on one process: positions within 1e-12 m, velocities within 1e-9 m/s (the equality tests'
// bounds), the same open pair and wall contacts by ids, the ledger's dissipated sums within
// 1e-9 relative. Every rank runs every test.
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/mpi_funnel_sink.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/simulation_checkpoint.hpp"
#include "sheared_bed.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

namespace {

using drumbeat::schema::Checkpoint;
using drumbeat::sim::MpiDomain;
using drumbeat::sim::MpiFunnelSink;
using drumbeat::sim::Simulation;
using drumbeat::sim::SimulationCheckpoint;
using drumbeat::sim::SimulationOptions;

constexpr int kBefore = 200; // steps of one process before the checkpoint
constexpr int kAfter = 300;  // steps after it

drumbeat::schema::Scene scene() {
    return drumbeat::schema::SceneLoader::load_file(DRUMBEAT_SOURCE_DIR
                                                    "/tests/scenes/tiny-drum.json");
}

SimulationOptions one_thread() {
    SimulationOptions o;
    o.threads = 1;
    return o;
}

/// The sheared bed after kBefore steps of one process, as its checkpoint.
const Checkpoint& saved() {
    static const Checkpoint cp = [] {
        Simulation sim(scene(), one_thread());
        drumbeat::sim::test::place(sim,
                                   drumbeat::sim::test::sheared_bed(scene(), one_thread(), 0.05));
        drumbeat::recorder::MemorySink memory;
        sim.set_sink(&memory);
        sim.run(sim.time_step() * kBefore);
        return SimulationCheckpoint::capture(sim);
    }();
    return cp;
}

struct Restored {
    std::size_t held_at_restore = 0;
    Checkpoint end; ///< arrays on rank 0 alone under a domain
};

/// The checkpoint restored (on ranks with `domain`), kAfter steps, a checkpoint.
Restored go_on(MpiDomain* domain) {
    Simulation sim(scene(), one_thread());
    SimulationCheckpoint::add_particles(sim, saved());
    drumbeat::recorder::MemorySink memory;
    MpiFunnelSink funnel(MPI_COMM_WORLD, &memory);
    if (domain != nullptr) {
        sim.set_domain(domain);
    }
    SimulationCheckpoint::restore(sim, saved(), 1);
    Restored out;
    out.held_at_restore = sim.held();
    sim.set_sink(domain != nullptr ? static_cast<drumbeat::recorder::EventSink*>(&funnel)
                                   : &memory);
    sim.run(sim.time_step() * kAfter);
    out.end = SimulationCheckpoint::capture(sim);
    sim.flush_events();
    if (domain != nullptr) {
        funnel.end_run({});
    }
    return out;
}

int rank() {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int ranks() {
    int r = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &r);
    return r;
}

/// A checkpoint's rows of `name` (three values a row) by particle id.
std::vector<double> vec3_by_id(const Checkpoint& cp, const std::string& name) {
    const auto ids = cp.get<std::uint32_t>("particle_id");
    const auto rows = cp.get<double>(name, 3);
    std::vector<double> out(rows.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
        for (std::size_t c = 0; c < 3; ++c) {
            out[3 * ids[k] + c] = rows[3 * k + c];
        }
    }
    return out;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) {
        return HUGE_VAL;
    }
    double d = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
        const double e = std::abs(a[k] - b[k]);
        d = std::isfinite(e) ? std::max(d, e) : HUGE_VAL;
    }
    return d;
}

/// The open contacts of a checkpoint: the pairs with a record by ids (smaller first) and the
/// particles' open walls (id, wall bits).
std::set<std::pair<std::uint32_t, std::uint32_t>> open_contacts(const Checkpoint& cp) {
    const auto ids = cp.get<std::uint32_t>("particle_id");
    const auto pairs = cp.get<std::uint32_t>("neighbour_pairs", 2);
    const auto slot = cp.get<std::int32_t>("contact_slot");
    const auto walls = cp.get<std::uint8_t>("wall_active");
    std::set<std::pair<std::uint32_t, std::uint32_t>> out;
    for (std::size_t k = 0; k < slot.size(); ++k) {
        if (slot[k] >= 0) {
            const std::uint32_t a = ids[pairs[2 * k]];
            const std::uint32_t b = ids[pairs[2 * k + 1]];
            out.insert({std::min(a, b), std::max(a, b)});
        }
    }
    for (std::size_t k = 0; k < walls.size(); ++k) {
        if (walls[k] != 0) {
            out.insert({ids[k], 0xff000000U + walls[k]}); // (no id reaches that far)
        }
    }
    return out;
}

} // namespace

TEST_CASE("A restore on ranks keeps each rank's region and goes on as one process", "[mpi]") {
    const Restored one = go_on(nullptr);
    MpiDomain domain(MPI_COMM_WORLD);
    const Restored many = go_on(&domain);
    const std::size_t n = one.held_at_restore;
    // The first and last ranks' regions (a slab and a halo on one side) lie inside the drum's
    // length; a middle rank's may cover the tiny drum's 4 cm.
    if (ranks() > 1 && (rank() == 0 || rank() == ranks() - 1)) {
        CHECK(many.held_at_restore < n);
    }
    CHECK(many.held_at_restore <= n);
    if (rank() != 0) {
        return;
    }
    const Checkpoint& a = one.end;
    const Checkpoint& b = many.end;
    CHECK(max_difference(vec3_by_id(a, "particle_position"), vec3_by_id(b, "particle_position")) <=
          1e-12);
    CHECK(max_difference(vec3_by_id(a, "particle_velocity"), vec3_by_id(b, "particle_velocity")) <=
          1e-9);
    CHECK(open_contacts(a) == open_contacts(b));
    CHECK_FALSE(open_contacts(a).empty());
    const auto la = a.get<double>("ledger_sums", 7);
    const auto lb = b.get<double>("ledger_sums", 7);
    for (std::size_t k = 0; k < 3; ++k) { // dissipated: normal, tangential, rolling
        INFO("ledger sum " << k);
        CHECK(std::abs(la[k] - lb[k]) <= 1e-9 * std::abs(la[k]));
    }
}
