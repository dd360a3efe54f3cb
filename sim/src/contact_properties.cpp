#include "drumbeat/sim/contact_properties.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_figures.hpp"

#include <cmath>
#include <fmt/format.h>

namespace drumbeat::sim {

namespace {

using Figures = schema::SceneFigures;

void fill_common(PairProperties& p, double restitution, double mu_s, double mu_r) {
    p.beta = damping_beta(restitution);
    p.restitution = restitution;
    p.static_friction = mu_s;
    p.rolling_friction = mu_r;
    p.k_hertz = 4.0 / 3.0 * p.e_star * std::sqrt(p.r_star);
    constexpr double two_sqrt_5_6 = 1.8257418583505538; // 2√(5/6)
    p.kn_root = 2.0 * p.e_star * std::sqrt(p.r_star);
    p.kt_root = 8.0 * p.g_star * std::sqrt(p.r_star);
    p.cn_quarter = -two_sqrt_5_6 * p.beta * std::sqrt(p.kn_root * p.m_star);
    p.ct_quarter = -two_sqrt_5_6 * p.beta * std::sqrt(p.kt_root * p.m_star);
}

} // namespace

double damping_beta(double restitution) {
    if (!(restitution > 0.0 && restitution <= 1.0)) {
        throw InternalError(
            fmt::format("restitution {} outside (0, 1] reached the contact model", restitution));
    }
    return Figures::beta(restitution);
}

PairProperties PairProperties::particles(const ElasticBody& i, const ElasticBody& j,
                                         double restitution, double static_friction,
                                         double rolling_friction) {
    PairProperties p;
    p.e_star = Figures::effective_young(i.shear_modulus, i.poisson, j.shear_modulus, j.poisson);
    p.g_star = Figures::effective_shear(i.shear_modulus, i.poisson, j.shear_modulus, j.poisson);
    p.r_star = i.radius * j.radius / (i.radius + j.radius);
    p.m_star = i.mass * j.mass / (i.mass + j.mass);
    p.wall = false;
    fill_common(p, restitution, static_friction, rolling_friction);
    return p;
}

PairProperties PairProperties::particle_wall(const ElasticBody& pb, double g_wall, double nu_wall,
                                             double restitution, double static_friction,
                                             double rolling_friction) {
    PairProperties p;
    p.e_star = Figures::effective_young(pb.shear_modulus, pb.poisson, g_wall, nu_wall);
    p.g_star = Figures::effective_shear(pb.shear_modulus, pb.poisson, g_wall, nu_wall);
    p.r_star = pb.radius;
    p.m_star = pb.mass;
    p.wall = true;
    fill_common(p, restitution, static_friction, rolling_friction);
    return p;
}

// The closed-form figures live once, in schema::SceneFigures (what `--check` prints).
double rayleigh_time(double radius, double density, double shear_modulus, double poisson) {
    return Figures::rayleigh_time(radius, density, shear_modulus, poisson);
}

double hertz_contact_time(const PairProperties& p, double speed) {
    return Figures::hertz_contact_time(p.m_star, p.r_star, p.e_star, speed);
}

double hertz_peak_overlap(const PairProperties& p, double speed) {
    return Figures::hertz_peak_overlap(p.m_star, p.r_star, p.e_star, speed);
}

} // namespace drumbeat::sim
