// Unit tests of the contact models against the docs/PHYSICS.md numbers and hand-evaluated formulas.
#include "drumbeat/sim/contact_model.hpp"
#include "drumbeat/sim/contact_properties.hpp"
#include "drumbeat/sim/hertz_normal.hpp"
#include "drumbeat/sim/mindlin_tangential.hpp"
#include "drumbeat/sim/rolling_friction.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <utility>

using namespace drumbeat::sim;

namespace {

ElasticBody glass(double diameter) {
    const double r = 0.5 * diameter;
    return {22e9, 0.25, r, 2500.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r};
}

} // namespace

TEST_CASE("equivalent properties match docs/PHYSICS.md §1 derived figures", "[unit]") {
    const auto pp = PairProperties::particles(glass(0.006), glass(0.012), 0.8185, 0.435, 0.01);
    const auto pw = PairProperties::particle_wall(glass(0.012), 3e9, 0.35, 0.722, 0.5, 0.055);
    CHECK(pp.e_star == Approx(29.33e9).epsilon(1e-3));
    CHECK(pp.g_star == Approx(6.29e9).epsilon(1e-3));
    CHECK(pw.e_star == Approx(7.98e9).epsilon(1e-3));
    CHECK(pw.g_star == Approx(1.59e9).epsilon(2e-3));
    CHECK(pp.r_star == Approx(0.002).epsilon(1e-12));
    CHECK(pp.m_star == Approx(2.51e-4).epsilon(2e-3));
    CHECK(pw.r_star == Approx(0.006).epsilon(1e-12));
    CHECK(pw.m_star == Approx(2.262e-3).epsilon(1e-3));
    CHECK(pw.wall);
    // β of docs/PHYSICS.md §8 item 1.
    CHECK(damping_beta(0.91) == Approx(-0.0300).margin(5e-5));
    CHECK(damping_beta(0.727) == Approx(-0.1010).margin(5e-5));
    CHECK(damping_beta(0.8185) == Approx(-0.0636).margin(5e-5));
    CHECK(damping_beta(1.0) == 0.0);
    CHECK_THROWS(damping_beta(0.0));
}

TEST_CASE("Rayleigh time and Hertz figures match PHYSICS.md tables", "[unit]") {
    CHECK(rayleigh_time(0.003, 2500, 22e9, 0.25) == Approx(3.46e-6).epsilon(2e-3));
    CHECK(rayleigh_time(0.003, 2500, 1e8, 0.25) == Approx(51.4e-6).epsilon(2e-3));
    const auto p66 = PairProperties::particles(glass(0.006), glass(0.006), 1, 0, 0);
    CHECK(hertz_peak_overlap(p66, 1.0) == Approx(6.71e-6).epsilon(2e-3));
    CHECK(hertz_contact_time(p66, 1.0) == Approx(19.7e-6).epsilon(3e-3));
    const auto p12w = PairProperties::particle_wall(glass(0.012), 3e9, 0.35, 1, 0, 0);
    CHECK(hertz_peak_overlap(p12w, 1.0) == Approx(26.0e-6).epsilon(3e-3));
    CHECK(hertz_contact_time(p12w, 1.0) == Approx(76.4e-6).epsilon(3e-3));
}

TEST_CASE("normal force: Hertz plus EDEM damping, tension allowed or clamped", "[unit]") {
    const auto p = PairProperties::particles(glass(0.006), glass(0.006), 0.727, 0.0, 0.0);
    const double delta = 2e-6;
    const double v_sep = 0.3; // separating: damping pulls (tension)
    ContactGeometry g;
    g.normal = Vec3::UnitX();
    g.overlap = delta;
    g.velocity_2 = Vec3(v_sep, 0, 0);
    // Hand formulas, docs/PHYSICS.md §2.2.
    const double e_star = p.e_star;
    const double f_el = 4.0 / 3.0 * e_star * std::sqrt(p.r_star) * std::pow(delta, 1.5);
    const double s_n = 2.0 * e_star * std::sqrt(p.r_star * delta);
    const double ln_e = std::log(0.727);
    const double beta = ln_e / std::sqrt(ln_e * ln_e + std::numbers::pi * std::numbers::pi);
    const double f_d = 2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(s_n * p.m_star) * v_sep;
    ContactHistory h;
    const auto f = ContactModel(drumbeat::schema::RollingModel::none, false).evaluate(p, g, h, 0.0);
    CHECK(f.force.x() == Approx(f_el + f_d).epsilon(1e-12));
    CHECK(f.force.x() < f_el);
    CHECK(f.opened);
    CHECK(f.elastic_energy ==
          Approx(8.0 / 15.0 * e_star * std::sqrt(p.r_star) * std::pow(delta, 2.5)).epsilon(1e-12));
    ContactHistory h2;
    g.velocity_2 = Vec3(50.0, 0, 0); // strong tension
    const auto clamped =
        ContactModel(drumbeat::schema::RollingModel::none, true).evaluate(p, g, h2, 0.0);
    CHECK(clamped.force.x() == Approx(0.0).margin(1e-12));
}

TEST_CASE("tangential spring, Coulomb cap with rescaled history, re-projection", "[unit]") {
    auto p = PairProperties::particles(glass(0.006), glass(0.006), 0.91, 0.435, 0.0);
    const double delta = 3e-6;
    const Vec3 n = Vec3::UnitX();
    const double s_t = 8.0 * p.g_star * std::sqrt(p.r_star * delta);
    SECTION("sticking: F_t = −S_t ξ − c_t v_t") {
        Vec3 hist(0, 1e-8, 0);
        const Vec3 v_t(0, 0.01, 0);
        const double dt = 1e-6;
        const auto r = MindlinTangential::update(p, delta, n, v_t, 10.0, hist, dt);
        const double c_t = -2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(s_t * p.m_star);
        CHECK(hist.y() == Approx(1e-8 + 0.01 * dt));
        CHECK(r.force.y() == Approx(-s_t * hist.y() - c_t * 0.01).epsilon(1e-12));
        CHECK_FALSE(r.sliding);
    }
    SECTION("sliding: |F_t| = μ|F_n| and ξ = −F_t/S_t") {
        Vec3 hist(0, 1e-5, 0);
        const double fn = 1.0;
        const auto r = MindlinTangential::update(p, delta, n, Vec3::Zero(), fn, hist, 1e-6);
        CHECK(r.sliding);
        CHECK(r.force.norm() == Approx(0.435 * fn).epsilon(1e-12));
        CHECK(r.force.y() < 0);
        CHECK(hist.y() == Approx(0.435 * fn / s_t).epsilon(1e-12));
        CHECK(r.slip == Approx(1e-5 - 0.435 * fn / s_t).epsilon(1e-9));
    }
    SECTION("history is re-projected onto the current tangent plane") {
        Vec3 hist(1e-8, 2e-8, 0);
        (void)MindlinTangential::update(p, delta, n, Vec3::Zero(), 10.0, hist, 1e-6);
        CHECK(hist.x() == 0.0);
        CHECK(hist.y() == Approx(2e-8));
    }
    SECTION("mu = 0: no tangential force") {
        p.static_friction = 0;
        Vec3 hist(0, 1e-8, 0);
        const auto r = MindlinTangential::update(p, delta, n, Vec3(0, 1, 0), 10.0, hist, 1e-6);
        CHECK(r.force.norm() == 0.0);
    }
}

TEST_CASE("rolling torques oppose the relative spin and dissipate", "[unit]") {
    const auto p = PairProperties::particles(glass(0.006), glass(0.006), 0.91, 0.4, 0.1);
    const auto pw = PairProperties::particle_wall(glass(0.006), 3e9, 0.35, 0.9, 0.5, 0.1);
    const Vec3 n = Vec3::UnitX();
    const Vec3 w1(0, 2.0, 1.0); // spin about n (x) must be ignored by rvd/type A
    const Vec3 w2(0, -1.0, 0.0);
    const double fn = 3.0;
    using drumbeat::schema::RollingModel;
    const RollingFriction rvd{RollingModel::rvd};
    const auto t = rvd.torques(p, n, 0.003, 0.003, w1, w2, fn);
    const Vec3 spin = (0.5 * (w1 + w2)).normalized(); // (0, 0.5, 0.5) has no x part
    CHECK((t.on_1 - (-0.1 * fn * p.r_star) * spin).norm() == Approx(0).margin(1e-15));
    CHECK((t.on_2 - t.on_1).norm() == 0.0);
    const RollingFriction ai{RollingModel::ai_type_a};
    const auto ta = ai.torques(p, n, 0.003, 0.003, w1, w2, fn);
    CHECK((ta.on_1 + ta.on_2).norm() == 0.0);
    CHECK(ta.on_1.dot(w1) + ta.on_2.dot(w2) < 0.0);
    CHECK(ta.on_1.norm() == Approx(0.1 * fn * p.r_star));
    const RollingFriction ct{RollingModel::constant_torque};
    const auto tc = ct.torques(p, n, 0.003, 0.003, w1, w2, fn);
    CHECK((tc.on_1 + 0.1 * fn * 0.003 * w1.normalized()).norm() == Approx(0).margin(1e-15));
    // A wall co-rotating with the particle: no torque.
    const auto tw = rvd.torques(pw, n, 0.003, 0.0, Vec3(0, 0, 4.0), Vec3(0, 0, 4.0), fn);
    CHECK(tw.on_1.norm() == 0.0);
}

TEST_CASE("contact step energies: work of the force samples over the step", "[unit]") {
    // Two samples of a sticking contact with constant velocities: the dissipated + stored +
    // residual energies must equal minus the trapezoid work computed here by hand.
    const auto p = PairProperties::particles(glass(0.006), glass(0.006), 0.8, 0.5, 0.0);
    const ContactModel model(drumbeat::schema::RollingModel::none, false);
    ContactHistory h;
    ContactGeometry g;
    g.normal = Vec3::UnitX();
    g.lever_1 = g.lever_2 = 0.003;
    g.velocity_2 = Vec3(-0.1, 0.02, 0.0);
    const double dt = 1e-6;
    g.overlap = 1e-6;
    const auto f0 = model.evaluate(p, g, h, dt);
    g.overlap += 0.1 * dt;
    const auto f1 = model.evaluate(p, g, h, dt);
    const Vec3 v_rel = g.velocity_2;
    const double work_first = 0.5 * dt * f0.force.dot(v_rel);
    const double work_second = 0.5 * dt * (f0.force + f1.force).dot(v_rel);
    CHECK(f0.opened);
    CHECK(-work_first == Approx(f0.dissipated_normal + f0.dissipated_tangential +
                                f0.elastic_energy - f0.elastic_residual)
                             .epsilon(1e-12));
    CHECK(-work_second == Approx(f1.dissipated_normal + f1.dissipated_tangential +
                                 (f1.elastic_energy - f0.elastic_energy) - f1.elastic_residual)
                              .epsilon(1e-10));
    CHECK(f1.dissipated_normal > 0.0);
    // Separation: the last sample's half work is accounted and the history reset.
    g.overlap = -1e-9;
    const auto f2 = model.evaluate(p, g, h, dt);
    CHECK(f2.closed);
    CHECK_FALSE(h.active);
    CHECK(-0.5 * dt * f1.force.dot(v_rel) ==
          Approx(f2.dissipated_normal + f2.dissipated_tangential - f1.elastic_energy -
                 f2.elastic_residual)
              .epsilon(1e-10));
}

TEST_CASE("the model's two-root coefficients equal the Hertz and Mindlin formulas", "[unit]") {
    // ContactModel::evaluate derives S_n, S_t, c_n, c_t from √δ and δ^{1/4} with per-pair
    // constants; here against the textbook forms of hertz_normal.hpp / mindlin_tangential.hpp.
    constexpr double two_sqrt_5_6 = 1.8257418583505538;
    for (const auto& p :
         {PairProperties::particles(glass(0.006), glass(0.012), 0.8185, 0.435, 0.01),
          PairProperties::particle_wall(glass(0.012), 3e9, 0.35, 0.722, 0.5, 0.055)}) {
        for (const double delta : {1e-9, 3e-7, 2e-5, 1.5e-4}) {
            const double root = std::sqrt(delta);
            const double quarter = std::sqrt(root);
            const double s_t = MindlinTangential::stiffness(p, delta);
            CHECK(p.kn_root * root == Approx(HertzNormal::stiffness(p, delta)).epsilon(1e-13));
            CHECK(p.kt_root * root == Approx(s_t).epsilon(1e-13));
            CHECK(p.cn_quarter * quarter ==
                  Approx(HertzNormal::damping_coefficient(p, delta)).epsilon(1e-13));
            CHECK(p.ct_quarter * quarter ==
                  Approx(-two_sqrt_5_6 * p.beta * std::sqrt(s_t * p.m_star)).epsilon(1e-13));
            CHECK(0.4 * HertzNormal::elastic_force(p, delta) * delta ==
                  Approx(HertzNormal::elastic_energy(p, delta)).epsilon(1e-13));
        }
    }
}

TEST_CASE("the pair variant (no work on body 2) gives the same forces and energies", "[unit]") {
    // With a ContactHistory evaluate skips work_on_2 and the torque_2 history; over an oblique,
    // spinning, sliding contact everything else must match the WallContactHistory variant bit
    // for bit.
    const auto p = PairProperties::particles(glass(0.006), glass(0.012), 0.8185, 0.435, 0.01);
    const ContactModel model(drumbeat::schema::RollingModel::rvd, false);
    WallContactHistory full;
    ContactHistory pair;
    ContactGeometry g;
    g.normal = Vec3(0.6, 0.8, 0.0);
    g.lever_1 = 0.003;
    g.lever_2 = 0.006;
    g.velocity_1 = Vec3(0.3, -0.2, 0.1);
    g.omega_1 = Vec3(5.0, -3.0, 20.0);
    g.omega_2 = Vec3(-4.0, 2.0, 1.0);
    const double dt = 5e-6;
    double work_full = 0.0;
    for (int step = 0; step < 40; ++step) {
        g.overlap = 2e-5 * std::sin(0.1 * (step + 1)); // opens, grows, closes after step 30
        const auto a = model.evaluate(p, g, full, dt);
        const auto b = model.evaluate(p, g, pair, dt);
        CHECK(b.force == a.force);
        CHECK(b.torque_1 == a.torque_1);
        CHECK(b.torque_2 == a.torque_2);
        CHECK(b.dissipated_normal == a.dissipated_normal);
        CHECK(b.dissipated_tangential == a.dissipated_tangential);
        CHECK(b.dissipated_rolling == a.dissipated_rolling);
        CHECK(b.elastic_residual == a.elastic_residual);
        CHECK(b.elastic_energy == a.elastic_energy);
        CHECK(b.closed == a.closed);
        CHECK(b.work_on_2 == 0.0);
        CHECK(pair.tangential == full.tangential);
        work_full += std::abs(a.work_on_2);
    }
    CHECK(work_full > 0.0); // the full variant did track work on body 2
    CHECK_FALSE(full.active);
}
