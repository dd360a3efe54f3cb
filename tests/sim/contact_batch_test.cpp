// The batched pair model (contact_batch.hpp) against the one-contact model (contact_model.hpp),
// the oracle: eight contact histories at a time over whole episodes (approach, touch, slide or
// stick, separate), every rolling model, with and without the tension clamp. The two are the one
// law (contact_model.hpp) over its two lane types and differ only in the order of a few sums
// and in FMA contraction (contact_lane.hpp): each output must agree to 1e-9 of that output's
// largest magnitude over the run.
#include "drumbeat/sim/contact_batch.hpp"
#include "drumbeat/sim/contact_model.hpp"
#include "drumbeat/sim/contact_properties.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace drumbeat::sim;
using drumbeat::schema::RollingModel;

namespace {

constexpr std::size_t kLanes = ContactBatch::kLanes;

ElasticBody glass(double radius) {
    return {1e8, 0.25, radius, 2500.0 * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius};
}

Vec3 random_vec(std::mt19937_64& rng, double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    return {u(rng), u(rng), u(rng)};
}

// Largest magnitude and largest difference of each named output.
struct Agreement {
    std::map<std::string, std::pair<double, double>> by_name;
    void add(const std::string& name, double oracle, double batch) {
        auto& [scale, diff] = by_name[name];
        scale = std::max(scale, std::abs(oracle));
        diff = std::max(diff, std::abs(oracle - batch));
    }
    void add(const std::string& name, const Vec3& oracle, const double (&batch)[3][kLanes],
             std::size_t l) {
        for (int c = 0; c < 3; ++c) {
            add(name, oracle[c], batch[c][l]);
        }
    }
};

// One lane's contact, prescribed: the overlap δ(t) = δ_max sin(πt/T) − 0.2 µm (touch, then
// separation at about T) along a normal turning at a constant rate about a random axis; the
// body velocities are independent random constants (the model takes geometry and velocities
// as given).
struct Lane {
    PairProperties props;
    ContactHistory history;
    Vec3 dir, axis, v_1, w_1, v_2, w_2;
    double r_1 = 0, r_2 = 0, peak = 0, period = 0, turn_rate = 0;
    [[nodiscard]] Vec3 d(double t) const {
        const double lap = peak * std::sin(std::numbers::pi * t / period) - 2e-7;
        const Eigen::AngleAxisd turn(turn_rate * t, axis);
        return (r_1 + r_2 - lap) * (turn * dir);
    }
};

void run_episodes(RollingModel rolling, bool clamp, std::uint64_t seed, Agreement& out,
                  int& touching_steps, int& sliding_steps, int& closed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const std::array<double, 2> radii{0.003, 0.006};
    const std::array<double, 3> restitution{0.91, 0.8185, 0.727};
    const ContactModel model(rolling, clamp);
    const double dt = 2e-6;
    std::array<Lane, kLanes> lanes;
    ContactBatch b;
    for (std::size_t l = 0; l < kLanes; ++l) {
        Lane& lane = lanes[l];
        lane.r_1 = radii[l % 2];
        lane.r_2 = radii[(l / 2) % 2];
        // Friction 0 in one lane of four (no grip), fast sliding in another.
        const double mu_s = l % 4 == 0 ? 0.0 : 0.5;
        const double mu_r = l % 3 == 0 ? 0.0 : 0.02;
        lane.props = PairProperties::particles(glass(lane.r_1), glass(lane.r_2), restitution[l % 3],
                                               mu_s, mu_r);
        lane.dir = random_vec(rng, 1.0).normalized();
        lane.axis = random_vec(rng, 1.0).normalized();
        lane.peak = 2e-6 + 2e-5 * unit(rng);
        lane.period = 1e-4 + 4e-4 * unit(rng);
        lane.turn_rate = 200.0 * unit(rng);
        lane.v_1 = random_vec(rng, 0.1);
        lane.v_2 = lane.v_1 + random_vec(rng, l % 4 == 1 ? 2.0 : 0.3);
        lane.w_1 = random_vec(rng, 50.0);
        lane.w_2 = random_vec(rng, 50.0);
    }
    for (int step = 0; step < 300; ++step) {
        const double t = step * dt;
        for (std::size_t l = 0; l < kLanes; ++l) {
            const Lane& lane = lanes[l];
            const Vec3 d = lane.d(t);
            for (int c = 0; c < 3; ++c) {
                b.d[c][l] = d[c];
                b.v_1[c][l] = lane.v_1[c];
                b.w_1[c][l] = lane.w_1[c];
                b.v_2[c][l] = lane.v_2[c];
                b.w_2[c][l] = lane.w_2[c];
            }
            b.r_1[l] = lane.r_1;
            b.r_2[l] = lane.r_2;
            const PairProperties& p = lane.props;
            b.load_properties(l, p);
            b.load_history(l, lane.history); // the oracle's: differences cannot build up
        }
        b.evaluate(rolling, clamp, dt);
        for (std::size_t l = 0; l < kLanes; ++l) {
            Lane& lane = lanes[l];
            const Vec3 d = lane.d(t);
            ContactGeometry g;
            g.normal = d.normalized();
            g.overlap = (b.r_1[l] + b.r_2[l]) - d.norm();
            g.lever_1 = b.r_1[l];
            g.lever_2 = b.r_2[l];
            g.velocity_1 = lane.v_1;
            g.omega_1 = lane.w_1;
            g.velocity_2 = lane.v_2;
            g.omega_2 = lane.w_2;
            const ContactForce f = model.evaluate(lane.props, g, lane.history, dt);
            touching_steps += f.in_contact ? 1 : 0;
            sliding_steps += f.sliding ? 1 : 0;
            closed += f.closed ? 1 : 0;
            REQUIRE((b.overlap[l] > 0.0) == f.in_contact);
            out.add("overlap", g.overlap, b.overlap[l]);
            out.add("force", f.force, b.force, l);
            out.add("torque_1", f.torque_1, b.torque_1, l);
            out.add("torque_2", f.torque_2, b.torque_2, l);
            out.add("approach_speed", f.approach_speed, b.approach_speed[l]);
            out.add("energy: elastic_energy", f.elastic_energy, b.elastic_energy[l]);
            out.add("energy: dissipated_normal", f.dissipated_normal, b.dissipated_normal[l]);
            out.add("energy: dissipated_tangential", f.dissipated_tangential,
                    b.dissipated_tangential[l]);
            out.add("energy: dissipated_rolling", f.dissipated_rolling, b.dissipated_rolling[l]);
            out.add("energy: elastic_residual", f.elastic_residual, b.elastic_residual[l]);
            ContactHistory h;
            b.store_history(l, h);
            REQUIRE(h.active == lane.history.active);
            out.add("history.tangential", lane.history.tangential, b.h_tangential, l);
            out.add("history.normal", lane.history.normal, b.h_normal, l);
            out.add("history.ft", lane.history.ft, b.h_ft, l);
            out.add("history.roll_1", lane.history.roll_1, b.h_roll_1, l);
            out.add("history.roll_2", lane.history.roll_2, b.h_roll_2, l);
            out.add("energy: history", lane.history.energy_normal + lane.history.energy_tangential,
                    h.energy_normal + h.energy_tangential);
        }
    }
}

} // namespace

TEST_CASE("the batched pair model agrees with the one-contact model over whole episodes",
          "[unit]") {
    struct Case {
        RollingModel rolling;
        bool clamp;
    };
    const std::vector<Case> cases{{RollingModel::rvd, false},
                                  {RollingModel::rvd, true},
                                  {RollingModel::ai_type_a, false},
                                  {RollingModel::constant_torque, false},
                                  {RollingModel::constant_torque, true},
                                  {RollingModel::none, false}};
    for (const Case& c : cases) {
        for (std::uint64_t seed = 1; seed <= 6; ++seed) {
            Agreement agreement;
            int touching = 0;
            int sliding = 0;
            int closed = 0;
            run_episodes(c.rolling, c.clamp, seed, agreement, touching, sliding, closed);
            INFO("rolling model " << static_cast<int>(c.rolling) << ", clamp " << c.clamp
                                  << ", seed " << seed);
            // The episodes reach every branch: contact, sliding, and separation.
            CHECK(touching > 100);
            CHECK(sliding > 10);
            CHECK(closed >= 4);
            // The energies of a step are differences of larger terms (ΔU against the work):
            // they share one scale, the largest energy of any kind.
            double energy_scale = 0;
            for (const auto& [name, sd] : agreement.by_name) {
                if (name.starts_with("energy")) {
                    energy_scale = std::max(energy_scale, sd.first);
                }
            }
            for (const auto& [name, sd] : agreement.by_name) {
                const double scale = name.starts_with("energy") ? energy_scale : sd.first;
                INFO(name << ": largest " << sd.first << ", largest difference " << sd.second
                          << ", scale " << scale);
                CHECK(sd.second <= 1e-9 * scale);
            }
        }
    }
}
