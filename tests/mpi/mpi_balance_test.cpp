// The work-balanced slabs (decomposition.balance = "work", slab_cut.hpp) on a drum whose work
// per particle differs along the axis (tests/scenes/banded-cloud.json: a bed of 6 mm beads in
// one half, beads spread with no pair in the other): each rank's work over the run, counted
// from what it evaluated at each force sample (MpiDomainStats: owned particles, candidate and
// touching pairs, open wall contacts, weighed as WorkWeight), is within 6 % of the mean with
// the work cut, where the count cut leaves it 12 % or more above; a repeated run gives the same
// bits (the weights are counts, not times). The equality of a work-balanced run with one
// process is tests/mpi/mpi_banded.sh (drumbeat-sim, frames and events). Every rank runs every
// test.
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/mpi_funnel_sink.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/slab_cut.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

namespace {

using drumbeat::schema::SlabBalance;
using drumbeat::sim::MpiDomain;
using drumbeat::sim::MpiFunnelSink;
using drumbeat::sim::Simulation;
using drumbeat::sim::Vec3;

constexpr int kBalanceSteps = 1500;

struct Balance {
    std::vector<double> work; ///< by rank: Σ over force samples
    std::vector<Vec3> x;      ///< by id
    std::uint64_t rebuilds = 0;
    std::uint64_t cuts = 0;       ///< rebuilds that cut new faces
    std::uint64_t migrations = 0; ///< owner changes, summed over the ranks
};

Balance run_banded(SlabBalance balance, double tolerance = 0.0) {
    const auto scene = drumbeat::schema::SceneLoader::load_file(
        DRUMBEAT_SOURCE_DIR "/tests/scenes/banded-cloud.json", {});
    drumbeat::sim::SimulationOptions options;
    options.threads = 1;
    Simulation sim(scene, options);
    sim.add_scene_particles();
    MpiDomain domain(MPI_COMM_WORLD);
    domain.set_balance(balance);
    domain.set_tolerance(tolerance);
    drumbeat::recorder::MemorySink memory;
    MpiFunnelSink funnel(MPI_COMM_WORLD, &memory);
    sim.set_domain(&domain);
    sim.set_sink(&funnel);
    for (int s = 0; s < kBalanceSteps; ++s) {
        sim.step();
    }
    sim.flush_events();
    sim.gather_state();
    funnel.end_run({});
    Balance out;
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    using drumbeat::sim::WorkWeight;
    const auto st = domain.stats();
    const double mine = static_cast<double>(st.particle_samples) +
                        WorkWeight::kCandidate * static_cast<double>(st.candidate_samples) +
                        WorkWeight::kTouching * static_cast<double>(st.touching_samples) +
                        WorkWeight::kWall * static_cast<double>(st.wall_samples);
    out.work.resize(static_cast<std::size_t>(size));
    MPI_Allgather(&mine, 1, MPI_DOUBLE, out.work.data(), 1, MPI_DOUBLE, MPI_COMM_WORLD);
    const auto gathered = sim.gathered_state().x; // by id (gather_state(): every rank)
    out.x.assign(gathered.begin(), gathered.end());
    REQUIRE(out.x.size() == sim.catalogue().size());
    out.rebuilds = domain.stats().rebuilds;
    out.cuts = domain.stats().cuts;
    MPI_Allreduce(&st.migrations, &out.migrations, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    return out;
}

/// The largest rank's work over the mean.
double imbalance(const Balance& b) {
    double sum = 0;
    double most = 0;
    for (const double w : b.work) {
        sum += w;
        most = std::max(most, w);
    }
    return most * static_cast<double>(b.work.size()) / std::max(sum, 1.0);
}

} // namespace

TEST_CASE("Work-balanced slabs even out the work of a drum that a count cut does not", "[mpi]") {
    const Balance count = run_banded(SlabBalance::count);
    const Balance work = run_banded(SlabBalance::work);
    INFO("count: max/mean " << imbalance(count) << ", work: max/mean " << imbalance(work));
    REQUIRE(work.rebuilds > 5); // the cut was remade from weights many times
    CHECK(imbalance(count) > 1.12);
    CHECK(imbalance(work) < 1.06);
    // the same run again: the same cut, the same bits
    const Balance again = run_banded(SlabBalance::work);
    CHECK(again.work == work.work);
    CHECK(again.x == work.x);
}

// decomposition.tolerance: the faces of the last rebuild stay while the largest slab's weight
// is within the tolerance above the mean (fewer faces cut, so fewer particles change owner for a
// face's drift: on the turning paper bed 21× fewer, docs/PERFORMANCE.md; here particles fly
// through the faces, so the owner changes are shown, not bounded); the work stays within the
// tolerance's reach of the even cut (the same 6 % bound as above: a kept count cut is 12 % off).
TEST_CASE("A tolerance keeps the faces while the slabs' work stays even", "[mpi]") {
    const Balance every = run_banded(SlabBalance::work, 0.0);
    const Balance kept = run_banded(SlabBalance::work, 0.02);
    INFO("tolerance 0: cuts " << every.cuts << " of " << every.rebuilds << ", owner changes "
                              << every.migrations << ", max/mean " << imbalance(every)
                              << "; 0.02: cuts " << kept.cuts << " of " << kept.rebuilds
                              << ", owner changes " << kept.migrations << ", max/mean "
                              << imbalance(kept));
    CHECK(every.cuts == every.rebuilds);
    CHECK(kept.cuts < kept.rebuilds);
    CHECK(imbalance(kept) < 1.06);
    // the count cut ignores the tolerance: new faces at every rebuild
    CHECK(run_banded(SlabBalance::count, 0.5).cuts == kept.rebuilds);
}
