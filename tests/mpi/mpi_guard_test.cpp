// The stability guard and settle() on R ranks against one process (docs/MPI.md "Communication"):
// each rank tests only the particles it owns and the ranks agree, so every rank stops with the
// one process's StabilityError (the same text, kind, step and particle) for a particle owned
// by a rank other than 0, and settle() ends at the step one process ends at. Every rank runs
// every test (collective); the one-process runs are each rank's own.
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/sim/drum_filler.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/stability_error.hpp"

#include <catch2/catch.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace {

using drumbeat::sim::MpiDomain;
using drumbeat::sim::Simulation;
using drumbeat::sim::SimulationOptions;
using drumbeat::sim::StabilityError;
using drumbeat::sim::StabilityFailure;
using drumbeat::sim::Vec3;

drumbeat::schema::Scene guard_scene() {
    return drumbeat::schema::SceneLoader::load_file(DRUMBEAT_SOURCE_DIR
                                                    "/tests/scenes/tiny-drum.json");
}

/// The tiny drum filled from its seed (the same on every rank), at rest but for the particle
/// of largest z (the last rank's slab), which gets `kick`. Returns that particle's id.
std::uint32_t fill(Simulation& sim, const drumbeat::schema::Scene& scene, const Vec3& kick) {
    const auto placed = drumbeat::sim::DrumFiller().fill(scene);
    std::size_t top = 0;
    for (std::size_t k = 1; k < placed.size(); ++k) {
        top = placed[k].position.z() > placed[top].position.z() ? k : top;
    }
    for (std::size_t k = 0; k < placed.size(); ++k) {
        sim.add_particle(placed[k].species, placed[k].position, k == top ? kick : Vec3::Zero());
    }
    return static_cast<std::uint32_t>(top);
}

SimulationOptions guard_options(double kinetic_energy_factor) {
    SimulationOptions o;
    o.threads = 1;
    o.overlap_limit = 1e9; // the escape, not the overlap on the way out, is what stops
    o.kinetic_energy_factor = kinetic_energy_factor;
    return o;
}

struct Stop {
    std::string what;
    StabilityFailure failure = StabilityFailure::overlap;
    std::uint64_t step = 0;
    std::int64_t particle = -2;
    std::uint32_t kicked = 0;
    int owner = -1; ///< decomposed: the rank that owned the kicked particle when the run stopped
};

/// The decomposed run stopped as one process did: the same failure, step, particle and message.
void check_same_stop(const Stop& one, const Stop& many) {
    INFO("one process: " << one.what);
    INFO("this rank:   " << many.what);
    CHECK(many.failure == one.failure);
    CHECK(many.step == one.step);
    CHECK(many.particle == one.particle);
    CHECK(many.what == one.what);
}

/// A bed's state by id.
struct Bed {
    std::vector<int> species;
    std::vector<Vec3> x, v, w;
};

Bed bed_of(const Simulation& sim) {
    Bed bed;
    const auto meta = sim.run_meta();
    const std::size_t n = sim.size();
    bed.species.resize(n);
    bed.x.resize(n);
    bed.v.resize(n);
    bed.w.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t id = sim.ids()[i];
        bed.species[id] = meta.particles.species[id];
        bed.x[id] = sim.positions()[i];
        bed.v[id] = sim.velocities()[i];
        bed.w[id] = sim.angular_velocities()[i];
    }
    return bed;
}

/// Steps until the guard stops the run (at most 2000 steps).
Stop run_to_stop(MpiDomain* domain, const Vec3& kick, double kinetic_energy_factor) {
    const auto scene = guard_scene();
    Simulation sim(scene, guard_options(kinetic_energy_factor));
    Stop out;
    out.kicked = fill(sim, scene, kick);
    if (domain != nullptr) {
        sim.set_domain(domain);
    }
    try {
        for (int s = 0; s < 2000; ++s) {
            sim.step();
        }
    } catch (const StabilityError& e) {
        out.what = e.what();
        out.failure = e.failure();
        out.step = e.step();
        out.particle = e.particle_id();
    }
    if (domain != nullptr) { // the owner of the last rebuild (the masks are kept)
        int mine = -1;
        for (const std::uint32_t i : domain->owned_particles()) {
            mine = sim.ids()[i] == out.kicked ? domain->rank() : mine;
        }
        MPI_Allreduce(&mine, &out.owner, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    }
    return out;
}

/// Whether every rank holds `value` (collective).
bool on_every_rank(bool value) {
    int mine = value ? 1 : 0;
    int all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    return all != 0;
}

} // namespace

// 500 m/s along the axis: the particle crosses the end cap within a few steps (the rebuild's
// test finds it, named from its owner's position).
TEST_CASE("A particle of another rank that leaves the drum stops every rank as one process",
          "[mpi]") {
    const Vec3 kick(0, 0, 500);
    const Stop one = run_to_stop(nullptr, kick, 10.0);
    REQUIRE(one.failure == StabilityFailure::escaped);
    REQUIRE(one.particle == one.kicked);
    MpiDomain domain(MPI_COMM_WORLD);
    const Stop many = run_to_stop(&domain, kick, 10.0);
    REQUIRE(many.owner > 0); // not rank 0's: its copy there is stale
    check_same_stop(one, many);
}

// The bound below the kicked particle's own kinetic energy: the step's end finds the run's
// kinetic energy above it and names the run's fastest particle, the kicked one.
TEST_CASE("Runaway kinetic energy names the same fastest particle on every rank as one process",
          "[mpi]") {
    const Vec3 kick(0, -3, 0);
    const Stop one = run_to_stop(nullptr, kick, 0.01);
    REQUIRE(one.failure == StabilityFailure::runaway_energy);
    REQUIRE(one.particle == one.kicked);
    MpiDomain domain(MPI_COMM_WORLD);
    const Stop many = run_to_stop(&domain, kick, 0.01);
    REQUIRE(many.owner > 0);
    check_same_stop(one, many);
}

// The same escape named from each rank's own copy of the particle (stale on a rank that holds
// it but does not own it, none on a rank whose arrays lack it): the ranks' messages then differ
// from one process's.
TEST_CASE("A guard message made from a rank's stale copy is detected", "[mpi]") {
    const Vec3 kick(0, 0, 500);
    const Stop one = run_to_stop(nullptr, kick, 10.0);
    MpiDomain domain(MPI_COMM_WORLD);
    domain.set_local_guard_values(true);
    const Stop many = run_to_stop(&domain, kick, 10.0);
    REQUIRE(many.owner > 0);
    REQUIRE(many.particle == one.particle);
    CHECK_FALSE(on_every_rank(many.what == one.what));
}

// From a bed settled for 0.2 s in one process (nearly at rest: there the decomposed and the
// one-process trajectories stay together for thousands of steps), settle() until the mean
// speed falls below a fifth of the bed's: the test is passed several checks after the first
// (at 50 ms), where each rank alone (its particles' Σ |v|, or its stale copies') would decide
// otherwise than the run's sum.
TEST_CASE("settle on the ranks ends at the step one process ends at", "[mpi]") {
    const auto scene = guard_scene();
    SimulationOptions o;
    o.threads = 1;
    static const Bed bed = [&] {
        Simulation sim(scene, o);
        fill(sim, scene, Vec3::Zero());
        sim.settle(0.2, 0.0); // 0.2 s whatever the speed
        return bed_of(sim);
    }();
    double mean = 0; // m/s
    for (const Vec3& v : bed.v) {
        mean += v.norm();
    }
    mean /= static_cast<double>(bed.v.size());
    const double max_time = 1.0;
    auto settle = [&](MpiDomain* domain) {
        Simulation sim(scene, o);
        for (std::size_t id = 0; id < bed.x.size(); ++id) {
            sim.add_particle(bed.species[id], bed.x[id], bed.v[id], bed.w[id]);
        }
        if (domain != nullptr) {
            sim.set_domain(domain);
        }
        const double settled = sim.settle(max_time, 0.2 * mean);
        return std::pair{settled, sim.steps()};
    };
    const auto one = settle(nullptr);
    REQUIRE(one.first > 0.053); // not at the first check (50 ms): the sum decides
    REQUIRE(one.first < 0.9 * max_time);
    MpiDomain domain(MPI_COMM_WORLD);
    const auto many = settle(&domain);
    CHECK(many.second == one.second);
    CHECK(many.first == one.first);
}
