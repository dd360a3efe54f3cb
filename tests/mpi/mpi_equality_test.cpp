// The run of R ranks (MpiDomain, MpiFunnelSink) against the same run in one process, from the
// same settled state (docs/MPI.md "Equal to one process"): positions within 1e-12 m, the same
// events (time, pair, energy), the same open contacts with none held by two ranks, the same
// ledger. The particles get an axial velocity so that they cross the slab boundaries, and
// contact histories have to move between ranks; a run that leaves the histories behind is
// shown to fail the same comparison. Every rank runs every test (collective).
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/mpi_funnel_sink.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "sheared_bed.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <tuple>
#include <vector>

namespace {

using drumbeat::schema::CollisionEvent;
using drumbeat::schema::EventIds;
using drumbeat::sim::MpiDomain;
using drumbeat::sim::MpiFunnelSink;
using drumbeat::sim::Simulation;
using drumbeat::sim::SimulationOptions;
using drumbeat::sim::Vec3;

constexpr int kSteps = 400;

drumbeat::schema::Scene test_scene() {
    return drumbeat::schema::SceneLoader::load_file(
        DRUMBEAT_SOURCE_DIR "/tests/scenes/tiny-drum.json", {"output.event_ids=true"});
}

SimulationOptions one_thread(unsigned sort_every = SimulationOptions{}.sort_every_rebuilds) {
    SimulationOptions o;
    o.threads = 1;
    o.sort_every_rebuilds = sort_every;
    return o;
}

const drumbeat::sim::test::ShearedBed& settled() {
    static const auto s = drumbeat::sim::test::sheared_bed(test_scene(), one_thread(), 0.05);
    return s;
}

void place(Simulation& sim) {
    drumbeat::sim::test::place(sim, settled());
}

struct Outcome {
    std::vector<Vec3> x;                ///< by id
    std::vector<CollisionEvent> events; ///< rank 0: every rank's, in the sink's order
    std::vector<EventIds> ids;
    std::vector<EventIds> open; ///< rank 0: every rank's open contacts
    drumbeat::schema::LedgerRecord first{}, last{};
    double event_energy = 0; ///< J, Σ over the ranks
    std::uint64_t migrations = 0, moved_pairs = 0, ghosts = 0;
    /// decomposed: rebuilds that cut new faces (gathering every z) and that kept them
    std::uint64_t cuts = 0, kept_faces = 0;
    /// decomposed: on every rank, its wall records are those of its own open wall contacts
    bool walls_own = true;
    /// decomposed: the first and last ranks hold fewer particles than the run (their own and
    /// their region's), and particles entered the ranks' regions
    bool held_part = true;
    std::uint64_t appended = 0;
    std::uint64_t held = 0; ///< decomposed: Σ over the ranks of the particles their arrays hold
};

/// Positions by id: one process from its arrays; decomposed, the state gather_state() left by
/// id (a rank's arrays hold its region's particles alone).
std::vector<Vec3> by_id(const Simulation& sim) {
    const auto gathered = sim.gathered_state().x;
    if (!gathered.empty()) {
        return {gathered.begin(), gathered.end()};
    }
    std::vector<Vec3> x(sim.size());
    for (std::size_t i = 0; i < sim.held(); ++i) {
        x[sim.ids()[i]] = sim.positions()[i];
    }
    return x;
}

/// kSteps steps in one process (domain == nullptr) or decomposed.
Outcome run(MpiDomain* domain, unsigned sort_every = SimulationOptions{}.sort_every_rebuilds) {
    Simulation sim(test_scene(), one_thread(sort_every));
    place(sim);
    drumbeat::recorder::MemorySink memory;
    MpiFunnelSink funnel(MPI_COMM_WORLD, &memory);
    drumbeat::recorder::EventSink* sink =
        domain != nullptr ? static_cast<drumbeat::recorder::EventSink*>(&funnel) : &memory;
    if (domain != nullptr) {
        sim.set_domain(domain);
    }
    sim.set_sink(sink);
    sim.step();         // the first force sample (and, decomposed, the first slabs)
    sim.gather_state(); // decomposed: every particle's state from its owner (collective)
    sink->write_ledger(sim.ledger());
    for (int s = 1; s < kSteps; ++s) {
        sim.step();
    }
    sim.flush_events();
    sim.gather_state();
    sink->write_ledger(sim.ledger());
    sink->end_run({});
    Outcome out;
    out.x = by_id(sim);
    out.events = memory.events().events;
    out.ids = memory.events().ids;
    if (!memory.ledger().empty()) {
        out.first = memory.ledger().front();
        out.last = memory.ledger().back();
    }
    out.open = sim.open_contact_ids();
    out.event_energy = sim.event_energy();
    const auto walls_open = static_cast<std::size_t>(
        std::count_if(out.open.begin(), out.open.end(), [](const EventIds& e) {
            return e.second > drumbeat::schema::kWallId - drumbeat::sim::kWallCount;
        }));
    int own = sim.wall_records() == walls_open ? 1 : 0;
    if (domain != nullptr) {
        // every rank's open contacts to rank 0; Σ event energy over the ranks
        int rank = 0, size = 1;
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &size);
        const int bytes = static_cast<int>(out.open.size() * sizeof(EventIds));
        std::vector<int> counts(static_cast<std::size_t>(size)), displs(counts.size(), 0);
        MPI_Allgather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
        for (std::size_t r = 1; r < counts.size(); ++r) {
            displs[r] = displs[r - 1] + counts[r - 1];
        }
        std::vector<EventIds> all(static_cast<std::size_t>(displs.back() + counts.back()) /
                                  sizeof(EventIds));
        MPI_Allgatherv(out.open.data(), bytes, MPI_BYTE, all.data(), counts.data(), displs.data(),
                       MPI_BYTE, MPI_COMM_WORLD);
        out.open = all;
        MPI_Allreduce(MPI_IN_PLACE, &out.event_energy, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        MPI_Allreduce(MPI_IN_PLACE, &own, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
        // (a middle rank's region, its slab and two halos of 13 mm, may cover the 4 cm drum)
        int part =
            (rank > 0 && rank < size - 1 && sim.held() <= sim.size()) || sim.held() < sim.size()
                ? 1
                : 0;
        MPI_Allreduce(MPI_IN_PLACE, &part, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
        out.held_part = part != 0;
        out.appended = domain->stats().appended_particles;
        MPI_Allreduce(MPI_IN_PLACE, &out.appended, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
        out.held = sim.held();
        MPI_Allreduce(MPI_IN_PLACE, &out.held, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
        const auto stats = domain->stats();
        std::uint64_t moved[3] = {stats.migrations, stats.moved_pair_records,
                                  stats.ghost_particles};
        MPI_Allreduce(MPI_IN_PLACE, moved, 3, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
        out.migrations = moved[0];
        out.moved_pairs = moved[1];
        out.ghosts = moved[2];
        out.cuts = stats.cuts; // (the same on every rank)
        out.kept_faces = stats.kept_faces;
    }
    out.walls_own = own != 0;
    return out;
}

int rank() {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

double max_distance(const Outcome& a, const Outcome& b) {
    double d = 0;
    for (std::size_t i = 0; i < a.x.size(); ++i) {
        d = std::max(d, (a.x[i] - b.x[i]).norm());
    }
    return d;
}

using Key = std::tuple<double, std::uint32_t, std::uint32_t, int, int, float>;

// A pair's ids as an unordered pair: the order of first and second is the evaluating rank's
// index order (its own after its re-sorts), as in one process it is that process's.
std::vector<std::pair<Key, const CollisionEvent*>> keyed(const Outcome& o) {
    std::vector<std::pair<Key, const CollisionEvent*>> out;
    for (std::size_t m = 0; m < o.events.size(); ++m) {
        const std::uint32_t a = std::min(o.ids[m].first, o.ids[m].second);
        const std::uint32_t b = std::max(o.ids[m].first, o.ids[m].second);
        out.push_back({{o.events[m].time, a, b, static_cast<int>(o.events[m].kind),
                        static_cast<int>(o.events[m].pair), o.events[m].energy()},
                       &o.events[m]});
    }
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    return out;
}

bool same_open(std::vector<EventIds> a, std::vector<EventIds> b) {
    const auto less = [](const EventIds& p, const EventIds& q) {
        return std::tie(p.first, p.second) < std::tie(q.first, q.second);
    };
    std::sort(a.begin(), a.end(), less);
    std::sort(b.begin(), b.end(), less);
    return a.size() == b.size() &&
           std::equal(a.begin(), a.end(), b.begin(), [](const EventIds& p, const EventIds& q) {
               return p.first == q.first && p.second == q.second;
           });
}

bool close(double a, double b, double rel) {
    return std::abs(a - b) <= rel * std::max({std::abs(a), std::abs(b), 1e-12});
}

/// With `keep` the slabs are work-balanced with a tolerance that every rebuild after the first
/// meets: the faces of the first cut stay, and no later rebuild gathers every particle's z
/// (MpiDomain::keep_faces). Without it, a count cut at every rebuild (MpiDomain's default).
void split(MpiDomain& domain, bool keep) {
    if (keep) {
        domain.set_balance(drumbeat::schema::SlabBalance::work);
        domain.set_tolerance(10.0);
    }
}

void require_equal(unsigned sort_every, bool keep = false) {
    const Outcome one = run(nullptr, sort_every);
    MpiDomain domain(MPI_COMM_WORLD);
    split(domain, keep);
    const Outcome many = run(&domain, sort_every);
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    INFO("ranks " << size);
    // the test exercises what it guards: particles changed rank, open histories moved
    REQUIRE(many.migrations > 0);
    REQUIRE(many.moved_pairs > 0);
    REQUIRE(many.ghosts > 0); // pairs reach across the slabs: ghosts travel every step
    if (keep) { // the migrations and moved records above come from rebuilds that kept the faces
        REQUIRE(many.cuts == 1);
        REQUIRE(many.kept_faces > 2);
    } else {
        REQUIRE(many.kept_faces == 0);
    }
    // one contact, one history: the ranks' open contacts together are the one process's, and
    // none is open on two ranks (same_open compares as multisets)
    CHECK(many.open.size() == one.open.size());
    CHECK(same_open(one.open, many.open));
    CHECK(close(one.event_energy, many.event_energy, 1e-9));
    // a rank keeps no wall record of a particle it handed over (nor, after the first cut, of
    // the particles it never owned): memory for its own wall contacts alone
    CHECK(one.walls_own);
    CHECK(many.walls_own);
    // a rank's arrays hold its own particles and its region's alone (kept_particles), and take
    // in those that enter its region
    CHECK(many.held_part);
    CHECK(many.appended > 0);
    CHECK(max_distance(one, many) <= 1e-12);
    if (rank() == 0) {
        const auto a = keyed(one);
        const auto b = keyed(many);
        REQUIRE(a.size() > 100);
        REQUIRE(a.size() == b.size());
        std::size_t differ = 0;
        for (std::size_t m = 0; m < a.size(); ++m) {
            const CollisionEvent& e = *a[m].second;
            const CollisionEvent& f = *b[m].second;
            // the record's energies are floats: equal to their rounding (double sums agree to
            // 1e-9, the total above)
            const bool same = std::get<0>(a[m].first) == std::get<0>(b[m].first) &&
                              std::get<1>(a[m].first) == std::get<1>(b[m].first) &&
                              std::get<2>(a[m].first) == std::get<2>(b[m].first) &&
                              e.kind == f.kind && e.pair == f.pair &&
                              close(e.energy(), f.energy(), 1e-6);
            if (!same && differ < 5) {
                UNSCOPED_INFO("event " << m << " t " << e.time << " vs " << f.time << " ids "
                                       << std::get<1>(a[m].first) << "," << std::get<2>(a[m].first)
                                       << " vs " << std::get<1>(b[m].first) << ","
                                       << std::get<2>(b[m].first) << " E " << e.energy() << " vs "
                                       << f.energy());
            }
            differ += same ? 0 : 1;
        }
        CHECK(differ == 0);
        // the sink's order: times never decrease
        for (std::size_t m = 1; m < many.events.size(); ++m) {
            REQUIRE(many.events[m].time >= many.events[m - 1].time);
        }
        // the ledger: the same sums, so the same closure
        for (const auto& [x, y] :
             {std::pair{one.last.elastic, many.last.elastic},
              std::pair{one.last.drive_work, many.last.drive_work},
              std::pair{one.last.dissipated_normal, many.last.dissipated_normal},
              std::pair{one.last.dissipated_tangential, many.last.dissipated_tangential},
              std::pair{one.last.dissipated_rolling, many.last.dissipated_rolling},
              std::pair{one.last.kinetic, many.last.kinetic},
              std::pair{one.first.elastic, many.first.elastic}}) {
            CHECK(close(x, y, 1e-9));
        }
        const auto defect = [](const Outcome& o) {
            const auto& r0 = o.first;
            const auto& r1 = o.last;
            return (r1.drive_work - r0.drive_work) -
                   (r1.kinetic + r1.rotational + r1.gravitational + r1.elastic -
                    (r0.kinetic + r0.rotational + r0.gravitational + r0.elastic)) -
                   (r1.dissipated_normal + r1.dissipated_tangential + r1.dissipated_rolling -
                    r0.dissipated_normal - r0.dissipated_tangential - r0.dissipated_rolling);
        };
        CHECK(std::abs(defect(one) - defect(many)) <=
              1e-9 * std::abs(many.last.dissipated_normal + many.last.dissipated_tangential));
    }
}

} // namespace

TEST_CASE("Decomposed run equals the one-process run from the same settled state", "[mpi]") {
    require_equal(SimulationOptions{}.sort_every_rebuilds);
}

// The particles re-sorted in space at every rebuild: the records move before the sort, the
// slabs and masks are chosen after it.
TEST_CASE("Decomposed run equals the one-process run with a re-sort at every rebuild", "[mpi]") {
    require_equal(1);
}

// A rebuild that keeps the last faces sends no z of every particle: the owners that change
// and each region's states named by id (MpiDomain::keep_faces).
TEST_CASE("Decomposed run equals the one-process run with the faces kept and no z gathered",
          "[mpi]") {
    require_equal(SimulationOptions{}.sort_every_rebuilds, true);
}

// keep_faces against the same faces found from every z gathered: the same owners, regions and
// states at every rebuild, so the same bits, and the ranks' arrays hold the same particles (a
// copy that left a rank's region and that no owner sent again is dropped as after the gather).
TEST_CASE("A rebuild that keeps the faces gives what the gather of every z gives", "[mpi]") {
    MpiDomain kept(MPI_COMM_WORLD);
    split(kept, true);
    const Outcome a = run(&kept);
    MpiDomain gathered(MPI_COMM_WORLD);
    split(gathered, true);
    gathered.set_gather_kept(true);
    const Outcome b = run(&gathered);
    REQUIRE(a.kept_faces > 2);
    REQUIRE(b.kept_faces == 0);
    REQUIRE(a.migrations > 0);
    CHECK(a.migrations == b.migrations);
    CHECK(a.moved_pairs == b.moved_pairs);
    CHECK(a.appended == b.appended);
    CHECK(a.held == b.held);
    CHECK(a.x == b.x);
    CHECK(a.event_energy == b.event_energy);
    if (rank() == 0) {
        CHECK(a.events.size() == b.events.size());
    }
}

TEST_CASE("A contact history left behind when a particle changes rank is detected", "[mpi]") {
    const Outcome one = run(nullptr);
    for (const bool keep : {false, true}) {
        INFO("faces kept " << keep);
        MpiDomain domain(MPI_COMM_WORLD);
        split(domain, keep);
        domain.set_move_records(false); // the records stay where they were evaluated
        const Outcome lost = run(&domain);
        // the same comparison as above fails: the new owner restarts the contact from nothing
        const bool equal = max_distance(one, lost) <= 1e-12 && same_open(one.open, lost.open) &&
                           close(one.event_energy, lost.event_energy, 1e-9);
        CHECK_FALSE(equal);
    }
}

// At a rebuild a particle that changes rank reaches its new owner with its state (its owner's
// current x, v, ω); one that arrives without it (the new owner goes on from a stale copy) shows.
TEST_CASE("A particle that changes rank without its state is detected", "[mpi]") {
    const Outcome one = run(nullptr);
    for (const bool keep : {false, true}) {
        INFO("faces kept " << keep);
        MpiDomain domain(MPI_COMM_WORLD);
        split(domain, keep);
        domain.set_drop_migrants(true);
        const Outcome lost = run(&domain);
        REQUIRE(lost.migrations > 0);
        CHECK(max_distance(one, lost) > 1e-12);
    }
}

// Between rebuilds a rank advances only its own particles: a ghost whose owner's new state
// does not arrive (one ghost a rebuild), or whose force does not reach its owner, shows.
TEST_CASE("A ghost left without its owner's state is detected", "[mpi]") {
    const Outcome one = run(nullptr);
    MpiDomain domain(MPI_COMM_WORLD);
    domain.set_drop_forward(true);
    const Outcome stale = run(&domain);
    CHECK(max_distance(one, stale) > 1e-12);
}

TEST_CASE("A force on a ghost that does not reach its owner is detected", "[mpi]") {
    const Outcome one = run(nullptr);
    MpiDomain domain(MPI_COMM_WORLD);
    domain.set_drop_reverse(true);
    const Outcome lost = run(&domain);
    CHECK(max_distance(one, lost) > 1e-12);
}
