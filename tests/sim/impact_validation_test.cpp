// Binary impacts against the analytic Hertz results (docs/PHYSICS.md §3).
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/sim/contact_properties.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "scene_builders.hpp"
#include "validation_log.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>

using namespace drumbeat;
using sim::Vec3;

namespace {

struct Impact {
    double rebound = 0;        ///< m/s, separation speed after the contact
    double peak_overlap = 0;   ///< m, largest sampled overlap
    double contact_time = 0;   ///< s, between zero crossings of δ (linear interpolation)
    double kinetic_before = 0; ///< J
    double kinetic_after = 0;  ///< J
    double steps_per_contact = 0;
};

double kinetic(const sim::Simulation& s) {
    double k = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double r = s.radii()[i];
        k += 0.5 * s.masses()[i] * s.velocities()[i].squaredNorm() +
             0.2 * s.masses()[i] * r * r * s.angular_velocities()[i].squaredNorm();
    }
    return k;
}

/// Species a hits species b (b >= 0, along x) or the low end cap (b < 0, along −z) head-on at
/// approach speed v0. The overlap is computed here from the positions.
Impact head_on(sim::Simulation& s, const schema::Scene& scene, int a, int b, double v0) {
    const double dt = s.time_step();
    const double ra = 0.5 * scene.species[static_cast<std::size_t>(a)].diameter;
    const double gap = 3.0 * dt * v0; // first touch after ~3 steps
    if (b >= 0) {
        const double rb = 0.5 * scene.species[static_cast<std::size_t>(b)].diameter;
        s.add_particle(a, Vec3(-ra - 0.5 * gap, 0, 0.5), Vec3(0.5 * v0, 0, 0));
        s.add_particle(b, Vec3(rb + 0.5 * gap, 0, 0.5), Vec3(-0.5 * v0, 0, 0));
    } else {
        s.add_particle(a, Vec3(0, 0, ra + gap), Vec3(0, 0, -v0));
    }
    const auto overlap = [&]() {
        const auto x = s.positions();
        return b >= 0 ? s.radii()[0] + s.radii()[1] - (x[1] - x[0]).norm() : ra - x[0].z();
    };
    Impact out;
    out.kinetic_before = kinetic(s);
    double prev = overlap();
    double t_start = -1;
    double t_end = -1;
    for (int n = 0; n < 100000 && t_end < 0; ++n) {
        s.step();
        const double d = overlap();
        const double t = s.time();
        out.peak_overlap = std::max(out.peak_overlap, d);
        if (prev <= 0 && d > 0) {
            t_start = t - dt * d / (d - prev);
        } else if (prev > 0 && d <= 0) {
            t_end = t - dt * d / (d - prev);
        }
        prev = d;
    }
    s.step();
    out.contact_time = t_end - t_start;
    out.steps_per_contact = out.contact_time / dt;
    out.kinetic_after = kinetic(s);
    const auto v = s.velocities();
    out.rebound = b >= 0 ? (v[1] - v[0]).x() : v[0].z();
    return out;
}

} // namespace

TEST_CASE("elastic head-on Hertz impact: peak overlap, contact time, e = 1", "[validation]") {
    auto scene = test::free_space_scene();
    test::set_interaction(scene, 0, 0, 1.0, 0.0, 0.0);
    sim::Simulation s(scene);
    const double v0 = 1.0;
    const auto imp = head_on(s, scene, 0, 0, v0);
    // Analytic (docs/PHYSICS.md §3), from properties computed here.
    const double m_star = 0.5 * test::sphere_mass(0.006);
    const double r_star = 0.0015;
    const double e_star = 1.0 / (2.0 * (1 - 0.0625) / (2 * 22e9 * 1.25));
    const double delta_max =
        std::pow(15.0 * m_star * v0 * v0 / (16.0 * e_star * std::sqrt(r_star)), 0.4);
    const double t_c = 2.9432 * delta_max / v0;
    INFO("steps per contact " << imp.steps_per_contact << ", delta_max " << imp.peak_overlap
                              << " vs " << delta_max << ", t_c " << imp.contact_time << " vs "
                              << t_c);
    test::report_validation(
        {"elastic head-on 6–6 mm glass impact at 1 m/s, G = 22 GPa, 25 % T_R: "
         "peak overlap",
         "δ_max = (15 m* v²/(16 E* √R*))^(2/5) = " + test::json_number(delta_max * 1e6) + " µm",
         "1 %", imp.peak_overlap * 1e6, "µm"});
    test::report_validation({"same impact: contact time",
                             "t_c = 2.9432 δ_max / v = " + test::json_number(t_c * 1e6) + " µs",
                             "1 %", imp.contact_time * 1e6, "µs"});
    test::report_validation(
        {"same impact: steps per contact", "more than 20", "—", imp.steps_per_contact, "steps"});
    test::report_validation({"same impact (e = 1, μ = 0): rebound speed / approach speed",
                             "1 (elastic)", "1e-3", imp.rebound / v0, ""});
    CHECK(imp.steps_per_contact > 20);
    CHECK(imp.peak_overlap == Approx(delta_max).epsilon(0.01));
    CHECK(imp.contact_time == Approx(t_c).epsilon(0.01));
    CHECK(imp.rebound == Approx(v0).epsilon(1e-3));
    // Elastic, frictionless: kinetic energy conserved through the contact, to the O(Δt²)
    // discretisation error of velocity Verlet (measured 6.4e-4 at 22.8 steps per contact)...
    CHECK(imp.kinetic_after == Approx(imp.kinetic_before).epsilon(1e-3));
    CHECK(s.dissipation().total() == Approx(0.0).margin(1e-15));
    // ... which is exactly the elastic residual the ledger reports, and shrinks as Δt².
    CHECK(imp.kinetic_before - imp.kinetic_after ==
          Approx(-s.elastic_residual()).margin(1e-9 * imp.kinetic_before));
    scene.time.step_fraction = 0.05;
    sim::Simulation fine(scene);
    const auto imp_fine = head_on(fine, scene, 0, 0, v0);
    const double err = std::abs(imp.kinetic_after / imp.kinetic_before - 1.0);
    const double err_fine = std::abs(imp_fine.kinetic_after / imp_fine.kinetic_before - 1.0);
    INFO("energy error " << err << " at 25 % T_R, " << err_fine << " at 5 % T_R");
    test::report_validation({"same impact: relative change of the kinetic energy at 25 % T_R",
                             "0 (conserved; velocity Verlet's error is O(Δt²))", "1e-3", err, ""});
    test::report_validation(
        {"same impact: relative change of the kinetic energy at 5 % T_R",
         "below a tenth of the error at 25 % T_R (= " + test::json_number(err / 10.0) + ")", "—",
         err_fine, ""});
    CHECK(err_fine < err / 10.0);
}

TEST_CASE("restitution recovered for particle pairs and walls at 25 % T_R", "[validation]") {
    struct Case {
        int a, b;
        double e;
        const char* name;
    };
    // e(6–6) 0.91, e(6–12) 0.8185, e(12–12) 0.727, e(6–wall) 0.90, e(12–wall) 0.722.
    const Case cases[] = {{0, 0, 0.91, "6–6 mm"},
                          {0, 1, 0.8185, "6–12 mm"},
                          {1, 1, 0.727, "12–12 mm"},
                          {0, -1, 0.90, "6 mm–wall"},
                          {1, -1, 0.722, "12 mm–wall"}};
    for (const auto& c : cases) {
        const auto scene = test::free_space_scene();
        sim::Simulation s(scene);
        const double v0 = 1.0;
        const auto imp = head_on(s, scene, c.a, c.b, v0);
        const double e_out = imp.rebound / v0;
        INFO("pair " << c.a << "-" << c.b << ": e_in " << c.e << " e_out " << e_out << " at "
                     << imp.steps_per_contact << " steps/contact");
        test::report_validation(
            {std::string("restitution ") + c.name + ", head-on at 1 m/s, G = 22 GPa, 25 % T_R",
             "the scene's e = " + test::json_number(c.e) +
                 " (the EDEM damping form, docs/PHYSICS.md §3)",
             "1 %", e_out, ""});
        CHECK(imp.steps_per_contact >= 20);
        CHECK(e_out == Approx(c.e).epsilon(0.01));
    }
}

TEST_CASE("head-on impact energy: loss = ½m*v²(1−e²) = the closed event's energy", "[validation]") {
    auto scene = test::free_space_scene();
    sim::Simulation s(scene);
    recorder::MemorySink sink;
    s.set_sink(&sink);
    const double v0 = 0.5;
    const auto imp = head_on(s, scene, 0, 1, v0);
    s.flush_events();
    const double m_star = 1.0 / (1.0 / test::sphere_mass(0.006) + 1.0 / test::sphere_mass(0.012));
    const double e = 0.8185;
    const double expected = 0.5 * m_star * v0 * v0 * (1.0 - e * e);
    const double lost = imp.kinetic_before - imp.kinetic_after;
    INFO("lost " << lost << " J, formula " << expected << " J, events " << s.event_energy()
                 << " J, residual " << s.elastic_residual() << " J");
    test::report_validation({"head-on 6–12 mm impact at 0.5 m/s: kinetic energy lost",
                             "½ m* v² (1 − e²) = " + test::json_number(expected) + " J", "3 %",
                             lost, "J"});
    test::report_validation(
        {"same impact: energy of its closed event − the elastic residual, against the loss",
         "the measured loss (" + test::json_number(lost) + " J)", "1e-9 relative",
         s.event_energy() - s.elastic_residual(), "J"});
    // e_out is within 1 % of e (previous test): 1 − e² within ~3 %.
    CHECK(lost == Approx(expected).epsilon(0.03));
    // The event's energy is the work of the damping forces along the discrete trajectory: it
    // equals the measured loss up to the elastic discretisation residual.
    CHECK(s.event_energy() == Approx(lost).epsilon(1e-3));
    CHECK(s.event_energy() - s.elastic_residual() == Approx(lost).epsilon(1e-9));
    REQUIRE(sink.events().size() == 1);
    const auto& ev = sink.events().events[0];
    CHECK(ev.kind == schema::EventKind::closed);
    CHECK(ev.pair == s.pair_table().index(0, 1));
    CHECK(ev.impact_speed == Approx(v0).epsilon(0.02));
    CHECK(ev.energy() == Approx(s.event_energy()).epsilon(1e-6));
    CHECK(ev.energy_tangential == Approx(0).margin(1e-12 * expected));
    // The contact point lies between the centres (x = 0 at first touch, moving little).
    CHECK(std::abs(ev.position[0]) < 1e-4);
    CHECK(s.closed_event_count() == 1);
    CHECK(s.open_contacts() == 0);
}
