// Rank 0 writes a decomposed run's output (frames, ledger rows, checkpoints) from the state
// gathered by id (Simulation::gathered_state) and the catalogue, not from its own arrays, whose
// rows of other ranks' particles are stale (docs/MPI.md "Output"). With every rank's rows
// outside its list region made unreadable after each rebuild (MpiDomain::set_poison_stale: x a
// kilometre away, v and ω NaN), the
// decomposed run's frames, ledger rows and checkpoint equal the one-process run's from the same
// settled state: frames to their float rounding, the particle energies within 1e-9, the
// checkpoint's positions within 1e-12 m (tests/mpi/mpi_equality_test.cpp's bound), its static
// arrays to the bit, its neighbour list as the same pairs and its open pair records under the
// same pairs within 1e-8 relative. Every rank runs every test.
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
#include <fmt/format.h>
#include <map>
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
using drumbeat::sim::Vec3;

constexpr int kSteps = 400;
constexpr int kFrames = 4; // frames within the run, after the one at t = 0

drumbeat::schema::Scene scene_with(double frame_interval) {
    return drumbeat::schema::SceneLoader::load_file(
        DRUMBEAT_SOURCE_DIR "/tests/scenes/tiny-drum.json",
        {fmt::format("output.frame_interval={}", frame_interval)});
}

SimulationOptions one_thread() {
    SimulationOptions o;
    o.threads = 1;
    return o;
}

/// The tiny drum settled for 0.05 s in one process, sheared along its axis (sheared_bed.hpp).
const drumbeat::sim::test::ShearedBed& bed() {
    static const auto b = drumbeat::sim::test::sheared_bed(scene_with(0.01), one_thread(), 0.05);
    return b;
}

struct Output {
    std::vector<drumbeat::schema::Frame> frames; ///< rank 0
    std::vector<drumbeat::schema::LedgerRecord> ledger;
    Checkpoint checkpoint;   ///< arrays on rank 0 alone
    bool stale_rows = false; ///< rank 0's arrays hold a poisoned row at the end
};

/// kSteps steps through Simulation::run (frames and ledger rows every kSteps / kFrames steps),
/// then a checkpoint.
Output run(MpiDomain* domain) {
    const double dt = Simulation(scene_with(0.01), one_thread()).time_step();
    Simulation sim(scene_with(dt * kSteps / kFrames), one_thread());
    drumbeat::sim::test::place(sim, bed());
    drumbeat::recorder::MemorySink memory;
    MpiFunnelSink funnel(MPI_COMM_WORLD, &memory);
    if (domain != nullptr) {
        sim.set_domain(domain);
        sim.set_sink(&funnel);
    } else {
        sim.set_sink(&memory);
    }
    sim.run(dt * kSteps);
    Output out;
    out.checkpoint = SimulationCheckpoint::capture(sim);
    for (const Vec3& v : sim.velocities()) {
        out.stale_rows = out.stale_rows || !v.allFinite();
    }
    sim.flush_events();
    if (domain != nullptr) {
        funnel.end_run({});
    }
    out.frames = memory.frames();
    out.ledger = memory.ledger();
    return out;
}

int rank() {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

bool close(double a, double b, double rel) {
    return std::abs(a - b) <= rel * std::max({std::abs(a), std::abs(b), 1e-12});
}

/// A checkpoint's rows of `name` (`cols` values a row) by particle id.
template <class T>
std::vector<T> by_id(const Checkpoint& cp, const std::string& name, std::size_t cols = 1) {
    const auto ids = cp.get<std::uint32_t>("particle_id");
    const auto rows = cp.get<T>(name, cols);
    std::vector<T> out(rows.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
        for (std::size_t c = 0; c < cols; ++c) {
            out[cols * ids[k] + c] = rows[cols * k + c];
        }
    }
    return out;
}

/// The largest |a − b| (infinite where one is not finite or the sizes differ).
template <class T>
double max_difference(const std::vector<T>& a, const std::vector<T>& b) {
    if (a.size() != b.size()) {
        return HUGE_VAL;
    }
    double d = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
        const double e = std::abs(static_cast<double>(a[k]) - static_cast<double>(b[k]));
        d = std::isfinite(e) ? std::max(d, e) : HUGE_VAL;
    }
    return d;
}

/// The neighbour list's pairs by ids, smaller first.
std::set<std::pair<std::uint32_t, std::uint32_t>> pairs_by_id(const Checkpoint& cp) {
    const auto ids = cp.get<std::uint32_t>("particle_id");
    const auto pairs = cp.get<std::uint32_t>("neighbour_pairs", 2);
    std::set<std::pair<std::uint32_t, std::uint32_t>> out;
    for (std::size_t m = 0; m + 1 < pairs.size(); m += 2) {
        const std::uint32_t a = ids[pairs[m]];
        const std::uint32_t b = ids[pairs[m + 1]];
        out.insert({std::min(a, b), std::max(a, b)});
    }
    return out;
}

/// The open pair records (contact_slot, one table) by their pairs' ids, smaller first, each
/// oriented from its smaller id (ContactStore::flip: the vectors of the pair's direction negated,
/// the two rolling springs swapped): the 30 values of its row (checkpoint_records.hpp).
std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<double>>
records_by_id(const Checkpoint& cp) {
    constexpr std::size_t kValues = 30;
    REQUIRE(cp.get_value<std::uint64_t>("contact_tables") == 1);
    const auto ids = cp.get<std::uint32_t>("particle_id");
    const auto pairs = cp.get<std::uint32_t>("neighbour_pairs", 2);
    const auto slot = cp.get<std::int32_t>("contact_slot");
    const auto rows = cp.get<double>("contact_records_0", kValues);
    REQUIRE(slot.size() == pairs.size() / 2);
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<double>> out;
    for (std::size_t k = 0; k < slot.size(); ++k) {
        if (slot[k] < 0) {
            continue;
        }
        const std::uint32_t a = ids[pairs[2 * k]];
        const std::uint32_t b = ids[pairs[2 * k + 1]];
        const auto row = static_cast<std::size_t>(slot[k]);
        REQUIRE(kValues * row + kValues <= rows.size());
        std::vector<double> r(rows.begin() + static_cast<std::ptrdiff_t>(kValues * row),
                              rows.begin() + static_cast<std::ptrdiff_t>(kValues * row + kValues));
        if (a > b) {
            for (const std::size_t c : {0, 1, 2, 3, 4, 5, 8, 9, 10}) {
                r[c] = -r[c];
            }
            std::swap_ranges(r.begin() + 11, r.begin() + 14, r.begin() + 14);
        }
        out.emplace(std::make_pair(std::min(a, b), std::max(a, b)), std::move(r));
    }
    return out;
}

/// The largest difference of two records' values, relative to the larger of each pair of values
/// (absolute below 1e-12), over the records of both (infinite where one lacks a pair).
double records_difference(const Checkpoint& a, const Checkpoint& b) {
    const auto ra = records_by_id(a);
    const auto rb = records_by_id(b);
    if (ra.size() != rb.size()) {
        return HUGE_VAL;
    }
    double d = 0;
    for (const auto& [pair, values] : ra) {
        const auto at = rb.find(pair);
        if (at == rb.end()) {
            return HUGE_VAL;
        }
        for (std::size_t c = 0; c < values.size(); ++c) {
            const double x = values[c];
            const double y = at->second[c];
            d = std::max(d, std::abs(x - y) / std::max({std::abs(x), std::abs(y), 1e-12}));
        }
    }
    return d;
}

} // namespace

TEST_CASE("Rank 0's output reads the gathered state, not its stale rows", "[mpi]") {
    const Output one = run(nullptr);
    MpiDomain domain(MPI_COMM_WORLD);
    domain.set_poison_stale(true);
    const Output many = run(&domain);
    if (rank() != 0) {
        return;
    }
    REQUIRE(many.stale_rows); // the poison is there: rank 0's arrays hold unreadable rows
    REQUIRE(one.frames.size() == kFrames + 1);
    REQUIRE(many.frames.size() == one.frames.size());
    for (std::size_t k = 0; k < one.frames.size(); ++k) {
        INFO("frame " << k);
        CHECK(many.frames[k].time == one.frames[k].time);
        // floats of values within 1e-12: equal, or a few of their ulps apart (|x| < 0.1 m,
        // |v| < 5 m/s)
        CHECK(max_difference(one.frames[k].position, many.frames[k].position) <= 1e-7);
        CHECK(max_difference(one.frames[k].velocity, many.frames[k].velocity) <= 2e-6);
    }
    REQUIRE(many.ledger.size() == one.ledger.size());
    for (std::size_t k = 0; k < one.ledger.size(); ++k) {
        INFO("ledger row " << k);
        CHECK(close(one.ledger[k].kinetic, many.ledger[k].kinetic, 1e-9));
        CHECK(close(one.ledger[k].rotational, many.ledger[k].rotational, 1e-9));
        CHECK(close(one.ledger[k].gravitational, many.ledger[k].gravitational, 1e-9));
    }
    const Checkpoint& a = one.checkpoint;
    const Checkpoint& b = many.checkpoint;
    // (found: x 3e-16 m, v 7e-13 m/s, ω 2e-10 rad/s on 2 and 3 ranks)
    CHECK(max_difference(by_id<double>(a, "particle_position", 3),
                         by_id<double>(b, "particle_position", 3)) <= 1e-12);
    CHECK(max_difference(by_id<double>(a, "particle_velocity", 3),
                         by_id<double>(b, "particle_velocity", 3)) <= 1e-9);
    CHECK(max_difference(by_id<double>(a, "particle_angular_velocity", 3),
                         by_id<double>(b, "particle_angular_velocity", 3)) <= 1e-7);
    CHECK(max_difference(by_id<double>(a, "neighbour_build_position", 3),
                         by_id<double>(b, "neighbour_build_position", 3)) <= 1e-12);
    for (const char* name :
         {"particle_radius", "particle_mass", "particle_inv_mass", "particle_inv_inertia"}) {
        INFO(name);
        CHECK(by_id<double>(a, name) == by_id<double>(b, name));
    }
    CHECK(by_id<std::uint8_t>(a, "particle_species") == by_id<std::uint8_t>(b, "particle_species"));
    CHECK(pairs_by_id(a) == pairs_by_id(b));
    // the open pair records, each under its pair (found: 17 records, 6e-10 relative apart)
    REQUIRE(records_by_id(a).size() >= 10);
    CHECK(records_difference(a, b) <= 1e-8);
    // the decomposed checkpoint is in id order
    const auto ids = b.get<std::uint32_t>("particle_id");
    for (std::size_t k = 0; k < ids.size(); ++k) {
        REQUIRE(ids[k] == k);
    }
}
