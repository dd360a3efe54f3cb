// A small rotating drum: ledger closure, events, determinism; the stability guard.
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/stability_error.hpp"
#include "small_drum.hpp"
#include "validation_log.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

using namespace drumbeat;
using sim::Vec3;

namespace {

/// drive − Δ(mechanical + elastic) − dissipated between the first and last ledger rows.
struct Closure {
    double drive = 0;
    double defect = 0;
};
Closure closure_of(const std::vector<schema::LedgerRecord>& rows) {
    const auto& a = rows.front();
    const auto& b = rows.back();
    const auto state = [](const schema::LedgerRecord& r) {
        return r.kinetic + r.rotational + r.gravitational + r.elastic;
    };
    const double dissipated =
        b.dissipated_normal + b.dissipated_tangential + b.dissipated_rolling -
        (a.dissipated_normal + a.dissipated_tangential + a.dissipated_rolling);
    Closure c;
    c.drive = b.drive_work - a.drive_work;
    c.defect = c.drive - (state(b) - state(a)) - dissipated;
    return c;
}

/// "N particles, Δt = … µs": the run's figures for the check's text.
std::string run_figures(const sim::Simulation& s) {
    return std::to_string(s.size()) + " particles, Δt = " + test::json_number(s.time_step() * 1e6) +
           " µs";
}

/// Reports the ledger closure |defect| / drive (%) of a run against the 1 % bound.
void report_closure(const std::string& run, const Closure& c) {
    test::report_validation({"ledger closure, " + run,
                             "drive work = Δ(kinetic + rotational + gravitational + elastic) + "
                             "dissipated",
                             "1 % of the drive work", 100.0 * std::abs(c.defect) / c.drive,
                             "% of the drive work"});
}

/// Reports Σ event energies + open contacts against the ledger's dissipation (relative).
void report_events(const std::string& run, const sim::Simulation& s) {
    const double total = s.dissipation().total();
    test::report_validation(
        {"events against the ledger, " + run,
         "Σ event energies + still-open contacts = the ledger's dissipation", "1e-9 relative",
         std::abs(s.event_energy() + s.open_contact_energy() - total) / total, "relative"});
}

/// The small test drum filled on a lattice, sorting every `every` rebuilds (0: never).
std::unique_ptr<sim::Simulation> lattice_drum(const schema::Scene& scene, unsigned every,
                                              int threads) {
    sim::SimulationOptions o;
    o.sort_every_rebuilds = every;
    o.threads = threads;
    auto s = std::make_unique<sim::Simulation>(scene, o);
    test::fill_lattice(*s, scene);
    return s;
}

/// Settles `s`, runs it 2 s into a memory sink and checks the ledger: `ledger_rows` rows, drive
/// work > 0, closure within 1 % of it, events + open contacts = the dissipation account. The
/// closure and event figures are reported under `label` + the run's figures.
void check_closure_over_2s(sim::Simulation& s, std::size_t ledger_rows, const std::string& label) {
    recorder::MemorySink sink;
    (void)s.settle(0.3, 1e-3);
    s.set_sink(&sink);
    s.run(2.0);
    REQUIRE(sink.ledger().size() == ledger_rows);
    const auto c = closure_of(sink.ledger());
    INFO("N " << s.size() << " dt " << s.time_step() << " drive " << c.drive << " J, closure "
              << c.defect << " J, events " << s.event_count());
    const std::string run = label + run_figures(s) + ", 2 s";
    report_closure(run, c);
    report_events(run, s);
    CHECK(c.drive > 0.0);
    CHECK(std::abs(c.defect) < 0.01 * c.drive);
    CHECK(s.event_energy() + s.open_contact_energy() ==
          Approx(s.dissipation().total()).epsilon(1e-9));
}

} // namespace

TEST_CASE("rotating drum: ledger closes to 1 % of the drive work, events add up", "[validation]") {
    const auto scene = test::small_drum_scene();
    sim::Simulation s(scene);
    test::fill_lattice(s, scene);
    REQUIRE(s.size() > 300);
    recorder::MemorySink sink;
    (void)s.settle(0.3, 1e-3);
    s.set_sink(&sink);
    s.run(0.4);
    const auto& rows = sink.ledger();
    REQUIRE(rows.size() == 9); // t = 0, 0.05, …, 0.4
    const auto& b = rows.back();
    const Closure c = closure_of(rows);
    const double drive = c.drive;
    const double closure = c.defect;
    INFO("N " << s.size() << " dt " << s.time_step() << " drive " << drive << " J (dissipated n "
              << b.dissipated_normal << " t " << b.dissipated_tangential << " r "
              << b.dissipated_rolling << "), closure " << closure << " J, residual "
              << s.elastic_residual() << " J, events " << s.event_count());
    const std::string run =
        "D = 0.1 m, L = 0.03 m, 60 rpm, G = 5e7 Pa, acrylic wall, " + run_figures(s) + ", 0.4 s";
    report_closure(run, c);
    test::report_validation(
        {"same run: closure defect against the integrator's elastic residual",
         "−(elastic residual) = " + test::json_number(-s.elastic_residual()) + " J",
         "1e-5 of the drive work", closure, "J"});
    report_events(run, s);
    CHECK(drive > 0.0);
    CHECK(std::abs(closure) < 0.01 * drive);
    // The closure defect is the contact model's elastic residual, up to the velocity-Verlet
    // boundary term Σ F²Δt²/8m and the force re-sampling when rotation starts (measured 2e-6).
    CHECK(closure == Approx(-s.elastic_residual()).margin(1e-5 * drive));
    // Events + still-open contacts = the ledger's dissipation.
    CHECK(s.event_energy() + s.open_contact_energy() ==
          Approx(s.dissipation().total()).epsilon(1e-9));
    // Events arrive in time order with segments for enduring contacts.
    REQUIRE_NOTHROW(sink.events().validate());
    std::size_t segments = 0;
    bool pairs_valid = true;
    for (const auto& e : sink.events().events) {
        segments += e.kind == schema::EventKind::segment ? 1 : 0;
        pairs_valid = pairs_valid && e.pair < s.pair_table().size();
    }
    CHECK(pairs_valid);
    CHECK(segments > 0);
    CHECK(sink.events().size() == s.event_count());
    CHECK(sink.frames().size() == rows.size());
    CHECK(sink.frames().back().particle_count() == s.size());
}

TEST_CASE("spin-up ramps the drum speed linearly and the ledger still closes", "[validation]") {
    auto scene = test::small_drum_scene();
    scene.drum.spin_up = 0.2;
    sim::Simulation s(scene);
    test::fill_lattice(s, scene);
    recorder::MemorySink sink;
    (void)s.settle(0.3, 1e-3);
    const double target = scene.drum_omega();
    CHECK(s.drum_omega() == 0.0); // rotation starts from rest
    s.set_sink(&sink);
    s.run(0.1);
    // ω(t) = ω_target · t / 0.2 at t = 0.1: half the speed, to one step.
    test::report_validation(
        {"spin-up over 0.2 s, the 0.1 m drum: drum speed at t = 0.1 s",
         "ω/2 = " + test::json_number(0.5 * target) + " rad/s",
         "one step's change (" + test::json_number(target * s.time_step() / 0.2) + " rad/s)",
         s.drum_omega(), "rad/s"});
    CHECK(s.drum_omega() == Approx(0.5 * target).margin(target * s.time_step() / 0.2));
    s.run(0.15);
    CHECK(s.drum_omega() == target);
    const auto c = closure_of(sink.ledger());
    INFO("drive " << c.drive << " J, closure " << c.defect << " J");
    report_closure("spin-up 0.2 s, then 0.05 s at speed, the 0.1 m drum, " + run_figures(s), c);
    CHECK(c.drive > 0.0);
    CHECK(std::abs(c.defect) < 0.01 * c.drive);
    CHECK(s.run_meta().drum_speed == target);
}

TEST_CASE("ledger closes to 1 % of the drive work over 2 s of a 2,000-particle drum",
          "[validation]") {
    // D = 0.15 m, L = 0.08 m at 40 rpm, G scaled to 5e7 Pa (the ledger's accounting does not
    // depend on the stiffness; the soft scale keeps the test at about a minute on 2 cores).
    // The wall is glass, not acrylic: with the scaled acrylic wall (E* ≈ 1.8e7 Pa) a 12 mm bead
    // driving a 6 mm bead into the wall at 0.5 m/s overlaps it by ≈ 6 % of its radius, and the
    // 5 % guard stopped this test at t = 1.19 s; a glass wall (E* ≈ 6.7e7 Pa) keeps it < 4 %.
    auto scene = test::paper_scene(0.15, 0.08, 40.0, 5e7);
    scene.drum.material = 0; // glass: see below
    scene.output.frame_interval = 0.1;
    scene.output.segment_interval = 0.01;
    sim::Simulation s(scene);
    test::fill_lattice(s, scene);
    REQUIRE(s.size() >= 2000);
    check_closure_over_2s(s, 21, "D = 0.15 m, L = 0.08 m, 40 rpm, G = 5e7 Pa, glass wall, ");
}

TEST_CASE("ledger closes to 1 % of the drive work over 2 s with the acrylic wall", "[validation]") {
    // The scenes' wall material (acrylic, scaled with the stiffness), which the 2,000-particle
    // test above cannot use at G = 5e7 Pa. The 334-particle drum of the first test for 2 s, at
    // G = 2e8 Pa: at 1e8 the run on two threads (a different, equally valid trajectory) stopped
    // at t = 1.11 s with a 5.14 % wall overlap, and at 5e7 the drum at 40 rpm stopped at 1.07 s
    // (5.15 %) — too close to the guard's 5 % for a test. At 2e8 the overlap is (1/2)^(2/3) of
    // that and the test passes on one and two threads. About 7 s of one core.
    auto scene = test::small_drum_scene();
    scene.stiffness.shear_modulus = 2e8;
    REQUIRE(scene.drum.material == 1);
    REQUIRE(scene.materials[1].name == "acrylic");
    sim::Simulation s(scene);
    test::fill_lattice(s, scene);
    check_closure_over_2s(s, 41, // t = 0, 0.05, …, 2
                          "D = 0.1 m, L = 0.03 m, 60 rpm, G = 2e8 Pa, acrylic wall, ");
}

TEST_CASE("fixed seed and thread count: identical results", "[integration]") {
    const auto scene = test::small_drum_scene();
    const auto run = [&scene]() {
        sim::Simulation s(scene);
        test::fill_lattice(s, scene);
        s.run(0.05);
        return std::make_pair(std::vector<Vec3>(s.positions().begin(), s.positions().end()),
                              s.event_count());
    };
    const auto first = run();
    const auto second = run();
    CHECK(first.second == second.second);
    REQUIRE(first.first.size() == second.first.size());
    bool identical = true;
    for (std::size_t i = 0; i < first.first.size(); ++i) {
        identical = identical && first.first[i] == second.first[i];
    }
    CHECK(identical);
}

TEST_CASE("spatial sorting relabels particles and contact histories exactly", "[integration]") {
    // Two identical runs of the rotating drum (settled, then 0.03 s turning: sliding wall contacts
    // and sheared pairs carry tangential history). One is re-sorted right after a rebuild; until
    // the next rebuild every force sum runs in the same order, so both stay equal by id to
    // rounding: a pair whose labels swap evaluates the same contact with bodies 1 and 2
    // exchanged, which changes the order of a few floating-point operations (last bits, seen
    // on 1 of ~400 particles over 70 steps). A pair whose labels swap must flip its history
    // (checked: without the flip of the tangential spring this fails by far more).
    const auto scene = test::small_drum_scene();
    const int threads = GENERATE(1, 2);
    INFO(threads << " threads");
    const auto plain = lattice_drum(scene, 0, threads);
    const auto sorted = lattice_drum(scene, 0, threads);
    for (auto* s : {plain.get(), sorted.get()}) {
        (void)s->settle(0.1, 1e-3);
        s->run(0.03);
    }
    // Sort right after a rebuild, so that a whole rebuild interval follows.
    const auto before = plain->neighbour_builds();
    for (int k = 0; k < 1000 && plain->neighbour_builds() == before; ++k) {
        plain->step();
        sorted->step();
    }
    REQUIRE(sorted->neighbour_builds() == plain->neighbour_builds());
    sorted->sort_particles();
    REQUIRE(sorted->sorts() == 1);
    std::size_t moved = 0;
    for (std::size_t i = 0; i < sorted->size(); ++i) {
        moved += sorted->ids()[i] != i ? 1 : 0;
    }
    CHECK(moved > sorted->size() / 2);
    const auto builds = plain->neighbour_builds();
    int steps = 0;
    while (steps < 400 && plain->neighbour_builds() == builds) {
        plain->step();
        sorted->step();
        ++steps;
    }
    INFO(steps << " steps after the sort, before the next rebuild");
    CHECK(steps > 20);
    // The last step rebuilt the list (new pair order, other round-off in its force sums).
    double dx = 0;
    double dv = 0;
    for (std::size_t i = 0; i < sorted->size(); ++i) {
        const auto id = sorted->ids()[i];
        dx = std::max(dx, (sorted->positions()[i] - plain->positions()[id]).norm());
        dv = std::max(dv, (sorted->velocities()[i] - plain->velocities()[id]).norm());
    }
    INFO("max |dx| " << dx << " m, max |dv| " << dv << " m/s");
    CHECK(dx < 1e-14);
    CHECK(dv < 1e-12);
    CHECK(sorted->open_contacts() == plain->open_contacts());
    // Frames and the particle table stay in id order.
    CHECK(sorted->frame().position == plain->frame().position);
    CHECK(sorted->run_meta().particles.species == plain->run_meta().particles.species);
    CHECK(sorted->run_meta().particles.radius == plain->run_meta().particles.radius);
}

TEST_CASE("a sort inside a step leaves that step's second kick on the sorted arrays",
          "[integration]") {
    // The sort runs inside the force evaluation, between the two half kicks of velocity Verlet,
    // and reallocates every per-particle array. A second kick that kept pointers from before
    // the force evaluation would update the freed arrays: the sorted run would lose half a
    // kick (|dv| ~ F dt / 2m ~ 1e-4 m/s here) or crash. Two runs, one sorting at its third
    // rebuild inside step(), one never, are the same computation until then, and agree by id
    // after the step that sorted (bound: the rounding of the rebuilt list's new pair order, as
    // in the test above; found bit for bit equal).
    const auto scene = test::small_drum_scene();
    const int threads = GENERATE(1, 2);
    INFO(threads << " threads");
    const auto plain = lattice_drum(scene, 0, threads);
    const auto sorted = lattice_drum(scene, 3, threads);
    for (int k = 0; k < 5000 && sorted->sorts() == 0; ++k) {
        plain->step();
        sorted->step();
    }
    REQUIRE(sorted->sorts() == 1);
    std::size_t moved = 0;
    double dx = 0;
    double dv = 0;
    double dw = 0;
    for (std::size_t i = 0; i < sorted->size(); ++i) {
        const auto id = sorted->ids()[i];
        moved += id != i ? 1 : 0;
        dx = std::max(dx, (sorted->positions()[i] - plain->positions()[id]).norm());
        dv = std::max(dv, (sorted->velocities()[i] - plain->velocities()[id]).norm());
        dw = std::max(dw,
                      (sorted->angular_velocities()[i] - plain->angular_velocities()[id]).norm());
    }
    INFO("max |dx| " << dx << " m, |dv| " << dv << " m/s, |dw| " << dw << " rad/s");
    CHECK(moved > 0);
    CHECK(dx < 1e-14);
    CHECK(dv < 1e-12);
    CHECK(dw < 1e-9);
}

TEST_CASE("sorting at every rebuild keeps the ledger closed on 1 and 2 threads", "[integration]") {
    auto scene = test::small_drum_scene();
    // 2 threads twice: fixed shares, and shares balanced by time (re-split at every rebuild).
    const int run = GENERATE(1, 2, 3);
    const int threads = run == 1 ? 1 : 2;
    INFO(threads << " threads" << (run == 3 ? ", balanced by time" : ""));
    sim::SimulationOptions o;
    o.sort_every_rebuilds = 1;
    o.threads = threads;
    o.balance_by_time = run == 3;
    sim::Simulation s(scene, o);
    test::fill_lattice(s, scene);
    recorder::MemorySink sink;
    (void)s.settle(0.1, 1e-3);
    s.set_sink(&sink);
    s.run(0.2);
    CHECK(s.sorts() > 5);
    if (run == 3) {
        const auto shares = s.thread_shares();
        CHECK(shares[0] + shares[1] == Approx(1.0).epsilon(1e-12));
        CHECK(std::min(shares[0], shares[1]) >= 0.1);
    }
    const auto c = closure_of(sink.ledger());
    INFO("drive " << c.drive << " J, closure defect " << c.defect << " J");
    CHECK(c.drive > 0.0);
    CHECK(std::abs(c.defect) < 0.01 * c.drive);
    CHECK(s.event_energy() + s.open_contact_energy() ==
          Approx(s.dissipation().total()).epsilon(1e-9));
    // Every event reached the sink, in time order (threads merge theirs in thread order).
    const auto& events = sink.events().events;
    CHECK(events.size() == s.event_count());
    CHECK(std::is_sorted(events.begin(), events.end(),
                         [](const auto& x, const auto& y) { return x.time < y.time; }));
}

TEST_CASE("stability guard stops with a clear message", "[unit]") {
    auto scene = test::free_space_scene();
    SECTION("overlap beyond 5 % of the smaller radius") {
        sim::Simulation s(scene);
        s.add_particle(0, Vec3(0, 0, 0.5));
        s.add_particle(1, Vec3(0.009 - 0.0002, 0, 0.5)); // δ = 0.2 mm = 6.7 % of 3 mm
        try {
            s.step();
            FAIL("no StabilityError");
        } catch (const sim::StabilityError& e) {
            CHECK(e.failure() == sim::StabilityFailure::overlap);
            CHECK(e.particle_id() == 0);
            CHECK_THAT(e.what(), Catch::Contains("overlap"));
            CHECK_THAT(e.what(), Catch::Contains("step_fraction"));
        }
    }
    SECTION("non-finite state") {
        // The step's one test per particle (bounds, kinetic sum) must catch a non-finite v
        // (which makes x non-finite at the drift) or ω (which x never sees), also on a
        // particle other than the first; check_state names it.
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const double inf = std::numeric_limits<double>::infinity();
        for (const bool spin : {false, true}) {
            for (const double bad : {nan, inf}) {
                sim::Simulation s(scene);
                s.add_particle(0, Vec3(0, 0, 0.3));
                const Vec3 value(0, bad, 0);
                s.add_particle(0, Vec3(0, 0, 0.5), spin ? Vec3::Zero() : value,
                               spin ? value : Vec3::Zero());
                try {
                    s.step();
                    FAIL("no StabilityError for a non-finite " << (spin ? "ω" : "v"));
                } catch (const sim::StabilityError& e) {
                    CHECK(e.failure() == sim::StabilityFailure::non_finite);
                    CHECK(e.particle_id() == 1);
                }
            }
        }
    }
    SECTION("a particle outside the drum") {
        sim::SimulationOptions options;
        options.overlap_limit = 1e9; // any position outside also overlaps a wall
        sim::Simulation s(scene, options);
        s.add_particle(0, Vec3(0.6, 0, 0.5));
        try {
            s.step();
            FAIL("no StabilityError");
        } catch (const sim::StabilityError& e) {
            CHECK(e.failure() == sim::StabilityFailure::escaped);
        }
    }
}

TEST_CASE("the guard catches the integrator failing at large time-step fractions", "[validation]") {
    // Two 6 mm beads meet at 1 m/s at true stiffness (t_c ≈ 19.7 µs, T_R = 3.46 µs). At 25 %
    // T_R the impact is fine; as the fraction grows the discrete contact overshoots and creates
    // energy, until the guard trips. docs/VALIDATION.md: no failure up to 4 × T_R; at 8 × T_R the
    // kinetic-energy bound (runaway energy) stops the run.
    double first_failure = 0;
    auto failure = sim::StabilityFailure::non_finite;
    for (const double fraction : {0.25, 0.5, 1.0, 2.0, 4.0, 8.0}) {
        auto scene = test::free_space_scene();
        scene.time.step_fraction = fraction;
        sim::Simulation s(scene);
        s.add_particle(0, Vec3(-0.0031, 0, 0.5), Vec3(0.5, 0, 0));
        s.add_particle(0, Vec3(0.0031, 0, 0.5), Vec3(-0.5, 0, 0));
        try {
            s.run(0.002);
        } catch (const sim::StabilityError& e) {
            first_failure = fraction;
            failure = e.failure();
            break;
        }
    }
    INFO("first failing fraction " << first_failure);
    test::report_validation({"stability guard: 6–6 mm impact at 1 m/s, G = 22 GPa, Δt = 0.25, "
                             "0.5, 1, 2, 4, 8 × T_R: the first fraction the guard stops",
                             "no failure up to 4 × T_R; the kinetic-energy bound stops 8 × T_R",
                             "exact", first_failure, "× T_R"});
    CHECK(first_failure == 8.0);
    CHECK(failure == sim::StabilityFailure::runaway_energy);
}

TEST_CASE("the steps-per-contact check's impact speed is max(ωD/2, 1 m/s)", "[unit]") {
    // Hand values: D = 0.1 m at 60 rpm has a shell speed 2π·0.05 = 0.314 m/s, below the 1 m/s
    // floor; D = 1 m at 60 rpm has π m/s. (ωD/2 + √(gD) would be 1.30 and 6.27 m/s.)
    const sim::Simulation small(test::paper_scene(0.1, 0.03, 60.0, 5e7));
    CHECK(small.impact_reference_speed() == 1.0);
    const sim::Simulation large(test::paper_scene(1.0, 0.03, 60.0, 5e7));
    CHECK(large.impact_reference_speed() == Approx(3.14159265358979).epsilon(1e-12));
    sim::SimulationOptions given;
    given.impact_speed = 2.5;
    CHECK(
        sim::Simulation(test::paper_scene(1.0, 0.03, 60.0, 5e7), given).impact_reference_speed() ==
        2.5);
}
