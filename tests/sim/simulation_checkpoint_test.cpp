// SimulationCheckpoint (simulation_checkpoint.hpp): a state saved and restored into a new
// Simulation goes on exactly as the one that saved it; the reference is the saving simulation
// itself stepped on, compared bit for bit.
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/simulation_checkpoint.hpp"
#include "small_drum.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

using namespace drumbeat;
using namespace drumbeat::sim;

namespace {

bool same_bits(std::span<const Vec3> a, std::span<const Vec3> b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

/// The small drum run for `seconds` of rotation on `threads` threads, sorting every 2 rebuilds
/// (so that the storage order has changed by the time of the checkpoint).
void start(Simulation& sim, const schema::Scene& scene, double seconds) {
    test::fill_lattice(sim, scene);
    sim.run(seconds);
}

SimulationOptions options(int threads) {
    SimulationOptions o;
    o.threads = threads;
    o.sort_every_rebuilds = 2;
    return o;
}

} // namespace

TEST_CASE("SimulationCheckpoint: a restored simulation steps on bit for bit", "[unit]") {
    const int threads = GENERATE(1, 2);
    const auto scene = test::small_drum_scene();
    Simulation a(scene, options(threads));
    start(a, scene, 0.03);
    REQUIRE(a.sorts() > 0);
    REQUIRE(a.open_contacts() > 0);
    const schema::Checkpoint cp = SimulationCheckpoint::capture(a);

    Simulation b(scene, options(threads));
    SimulationCheckpoint::add_particles(b, cp);
    SimulationCheckpoint::restore(b, cp);
    CHECK(b.time() == a.time());
    CHECK(b.steps() == a.steps());
    CHECK(same_bits(b.positions(), a.positions()));

    recorder::MemorySink sink_a;
    recorder::MemorySink sink_b;
    a.set_sink(&sink_a);
    b.set_sink(&sink_b);
    a.run(0.03);
    b.run(0.03);
    CHECK(b.time() == a.time());
    CHECK(same_bits(b.positions(), a.positions()));
    CHECK(same_bits(b.velocities(), a.velocities()));
    CHECK(same_bits(b.angular_velocities(), a.angular_velocities()));
    CHECK(b.event_count() == a.event_count());
    CHECK(b.drive_work() == a.drive_work());
    CHECK(b.dissipation().total() == a.dissipation().total());
    CHECK(b.neighbour_builds() == a.neighbour_builds());
    REQUIRE(sink_a.events().size() > 0);
    REQUIRE(sink_b.events().size() == sink_a.events().size());
    CHECK(std::memcmp(sink_b.events().events.data(), sink_a.events().events.data(),
                      sink_a.events().size() * sizeof(schema::CollisionEvent)) == 0);
}

TEST_CASE("SimulationCheckpoint: restore refuses a checkpoint of another particle count or step",
          "[unit]") {
    const auto scene = test::small_drum_scene();
    Simulation a(scene, options(1));
    start(a, scene, 0.005);
    const schema::Checkpoint cp = SimulationCheckpoint::capture(a);

    Simulation fewer(scene, options(1));
    fewer.add_particle(0, Vec3(0, -0.04, 0.015));
    CHECK_THROWS_AS(SimulationCheckpoint::restore(fewer, cp), SchemaMismatch);
    CHECK(fewer.size() == 1);

    auto other = scene;
    other.time.step = 0.5 * a.time_step();
    Simulation finer(other, options(1));
    SimulationCheckpoint::add_particles(finer, cp);
    CHECK_THROWS_AS(SimulationCheckpoint::restore(finer, cp), SchemaMismatch);
    // A branch may change the step: the state is taken, the clock starts at 0.
    SimulationCheckpoint::restore_as_start(finer, cp);
    CHECK(finer.time() == 0.0);
    CHECK(same_bits(finer.positions(), a.positions()));
    CHECK(finer.drive_work() == 0.0);
}

// A branch from a bed saved while the drum turned: the drum goes on at its speed (it does not
// stop and spin up from rest again), and a new speed is reached linearly over drum.spin_up from
// the saved one. Expected speeds from the scene's rpm: ω = 2π rpm / 60.
TEST_CASE("SimulationCheckpoint: a branch goes on at the saved drum speed", "[unit]") {
    auto scene = test::small_drum_scene();
    scene.drum.spin_up = 0.02;
    const double omega = 2.0 * M_PI * scene.drum.speed_rpm / 60.0;
    Simulation a(scene, options(1));
    start(a, scene, 0.03); // past the spin-up
    REQUIRE(a.drum_omega() == Approx(omega).epsilon(1e-12));
    const schema::Checkpoint cp = SimulationCheckpoint::capture(a);

    Simulation same(scene, options(1));
    SimulationCheckpoint::add_particles(same, cp);
    SimulationCheckpoint::restore_as_start(same, cp);
    CHECK(same.time() == 0.0);
    CHECK(same.drum_omega() == Approx(omega).epsilon(1e-12));
    same.run(0.01); // within the scene's spin-up time: no ramp, the speed is already reached
    CHECK(same.drum_omega() == Approx(omega).epsilon(1e-12));

    auto faster = scene;
    faster.drum.speed_rpm = 2.0 * scene.drum.speed_rpm;
    Simulation b(faster, options(1));
    SimulationCheckpoint::add_particles(b, cp);
    SimulationCheckpoint::restore_as_start(b, cp);
    CHECK(b.drum_omega() == Approx(omega).epsilon(1e-12));
    // Half-way through the spin-up (to the step): half-way between the two speeds.
    const auto half = static_cast<double>(std::llround(0.01 / b.time_step())) * b.time_step();
    b.run(half);
    CHECK(b.drum_omega() == Approx(omega + (2.0 * omega - omega) * half / 0.02).epsilon(1e-12));
    b.run(0.02);
    CHECK(b.drum_omega() == Approx(2.0 * omega).epsilon(1e-12));

    // A resume of the branch keeps where its spin-up started.
    const schema::Checkpoint mid = SimulationCheckpoint::capture(b);
    Simulation c(faster, options(1));
    SimulationCheckpoint::add_particles(c, mid);
    SimulationCheckpoint::restore(c, mid);
    CHECK(c.drum_omega_start() == Approx(omega).epsilon(1e-12));
}

// capture() with a writer hands each part over as it is made (Checkpoint::drain): the arrays,
// their order and bytes are those of a capture held whole, and the checkpoint never held more
// than a small part of them at once.
TEST_CASE("SimulationCheckpoint: a capture drained part by part equals one held whole", "[unit]") {
    const auto scene = test::small_drum_scene();
    Simulation a(scene, options(1));
    start(a, scene, 0.03);
    REQUIRE(a.open_contacts() > 0);
    const schema::Checkpoint whole = SimulationCheckpoint::capture(a);
    std::size_t total = 0;
    for (const auto& x : whole.arrays) {
        total += x.bytes.size();
    }
    schema::Checkpoint drained;
    std::vector<schema::CheckpointArray> written;
    std::size_t most = 0; // the most bytes the checkpoint held at a drain
    drained.writer = [&](schema::CheckpointArray&& array) {
        std::size_t held = 0;
        for (const auto& x : drained.arrays) {
            held += x.bytes.size(); // (this one's still counted: drain moves them one by one)
        }
        most = std::max(most, held);
        written.push_back(std::move(array));
    };
    SimulationCheckpoint::capture(a, drained);
    for (const auto& x : drained.arrays) {
        written.push_back(x); // what write_checkpoint drains at the commit
    }
    REQUIRE(written.size() == whole.arrays.size());
    for (std::size_t k = 0; k < written.size(); ++k) {
        INFO(whole.arrays[k].name);
        CHECK(written[k].name == whole.arrays[k].name);
        CHECK(written[k].type == whole.arrays[k].type);
        CHECK(written[k].cols == whole.arrays[k].cols);
        CHECK(written[k].bytes == whole.arrays[k].bytes);
    }
    CHECK(drained.drained_arrays + drained.arrays.size() == whole.arrays.size());
    CHECK(drained.drained_arrays > whole.arrays.size() / 2); // (drained as it went, not at the end)
    INFO("held at most " << most << " of " << total << " B");
    CHECK(most < total / 4);
}
