// The event funnel between frames (MpiFunnelSink, DomainHooks::drain_events): Simulation::run on
// ranks hands every rank's events to the writer on rank 0 every kDrainSteps steps, so that what
// a rank keeps stays bounded however long the frame interval (before, a rank kept every event
// since the last frame: with a frame interval of seconds, gigabytes, and more bytes than one
// MPI call can count). The events reach the writer in time order. Every rank runs every test.
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/mpi_funnel_sink.hpp"
#include "drumbeat/sim/simulation.hpp"

#include <catch2/catch.hpp>
#include <cstdint>
#include <mpi.h>

namespace {

using drumbeat::sim::DomainHooks;
using drumbeat::sim::MpiDomain;
using drumbeat::sim::MpiFunnelSink;
using drumbeat::sim::Simulation;

TEST_CASE("MPI funnel: between frames the ranks' events reach the writer every kDrainSteps "
          "steps, in time order",
          "[mpi]") {
    // No frame after the first (at t = 0) within the run.
    const auto scene = drumbeat::schema::SceneLoader::load_file(
        DRUMBEAT_SOURCE_DIR "/tests/scenes/banded-cloud.json", {"output.frame_interval=100"});
    drumbeat::sim::SimulationOptions options;
    options.threads = 1;
    Simulation sim(scene, options);
    sim.add_scene_particles();
    MpiDomain domain(MPI_COMM_WORLD);
    drumbeat::recorder::MemorySink memory;
    MpiFunnelSink funnel(MPI_COMM_WORLD, &memory);
    domain.set_event_drain([&] { funnel.drain(); });
    sim.set_domain(&domain);
    sim.settle(0.06, 0.0); // (no sink while it settles) into a bed whose contacts end often
    sim.set_sink(&funnel);
    constexpr std::uint64_t kDrains = 8;
    const std::uint64_t first = sim.steps();
    sim.run(static_cast<double>(kDrains * DomainHooks::kDrainSteps + 17) * sim.time_step());
    constexpr std::uint64_t every = DomainHooks::kDrainSteps;
    REQUIRE(sim.steps() / every - first / every >= kDrains); // the drains within the run

    // Every rank's events but those of the steps after the last drain were forwarded.
    std::uint64_t made = sim.event_count();
    MPI_Allreduce(MPI_IN_PLACE, &made, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    std::uint64_t kept = funnel.kept();
    MPI_Allreduce(MPI_IN_PLACE, &kept, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    std::uint64_t forwarded = funnel.forwarded();
    MPI_Bcast(&forwarded, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    REQUIRE(made > 200);
    CHECK(forwarded > 0);
    CHECK(4 * kept < made); // about the events of one drain interval of eight (and the collectors')
    CHECK(forwarded + kept <= made);

    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) {
        const auto& events = memory.events().events;
        REQUIRE(events.size() == forwarded);
        for (std::size_t k = 1; k < events.size(); ++k) {
            REQUIRE_FALSE(events[k].time < events[k - 1].time);
        }
    }
    sim.flush_events();
    funnel.end_run({});
}

} // namespace
