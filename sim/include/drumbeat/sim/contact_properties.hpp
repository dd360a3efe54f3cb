#pragma once
/// @file contact_properties.hpp
/// Equivalent contact properties of one pair type (docs/PHYSICS.md §2.1), precomputed once per pair
/// type (species–species and species–wall, indexed like the run's schema::PairTable) so that the
/// force loop does no divisions.
///
///   1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j          Pa     (E = 2G(1+ν))
///   1/G* = (2−ν_i)/G_i + (2−ν_j)/G_j            Pa
///   1/R* = 1/R_i + 1/R_j                        m      wall (flat, rigid): R* = R_i
///   1/m* = 1/m_i + 1/m_j                        kg     wall (infinite mass): m* = m_i
///   β    = ln e / √(ln²e + π²)                  −      β ≤ 0; e = 1 gives β = 0
///   k_H  = (4/3) E* √R*                         N/m^{3/2}
/// plus the interaction's restitution e, static friction μ_s and rolling friction μ_r.
///
/// Derived time scales (docs/PHYSICS.md §2.6, §3):
///   Rayleigh time      T_R = π R √(ρ/G) / (0.1631 ν + 0.8766)                       s
///   Hertz contact time t_c = 2.8682 (m*² / (R* E*² v))^{1/5}   (elastic, approach speed v)
///   peak overlap       δ_max = (15 m* v² / (16 E* √R*))^{2/5}                      m
namespace drumbeat::sim {

/// Elastic and inertial data of one body of a contact.
struct ElasticBody {
    double shear_modulus = 0; ///< Pa (the value used, after any stiffness scaling)
    double poisson = 0;       ///< −
    double radius = 0;        ///< m (unused for a wall)
    double mass = 0;          ///< kg (unused for a wall)
};

struct PairProperties {
    double e_star = 0;           ///< Pa
    double g_star = 0;           ///< Pa
    double r_star = 0;           ///< m
    double m_star = 0;           ///< kg
    double beta = 0;             ///< −, ≤ 0
    double restitution = 1;      ///< −
    double static_friction = 0;  ///< μ_s, −
    double rolling_friction = 0; ///< μ_r, −
    double k_hertz = 0;          ///< (4/3)E*√R*, N/m^{3/2}
    // Derived so that one contact costs two square roots, s = √δ and q = √s = δ^{1/4}
    // (hertz_normal.hpp, mindlin_tangential.hpp): S_n = kn_root·s, S_t = kt_root·s,
    // c_n = cn_quarter·q, c_t = ct_quarter·q.
    double kn_root = 0;    ///< 2E*√R*, N/m^{3/2}
    double kt_root = 0;    ///< 8G*√R*, N/m^{3/2}
    double cn_quarter = 0; ///< −2√(5/6)β√(kn_root m*), N·s/m^{5/4}
    double ct_quarter = 0; ///< −2√(5/6)β√(kt_root m*), N·s/m^{5/4}
    bool wall = false;     ///< second body is the (rigid, driven) drum wall

    /// Two particles i and j.
    static PairProperties particles(const ElasticBody& i, const ElasticBody& j, double restitution,
                                    double static_friction, double rolling_friction);
    /// Particle p against a flat rigid wall of shear modulus g_wall and Poisson ratio nu_wall.
    static PairProperties particle_wall(const ElasticBody& p, double g_wall, double nu_wall,
                                        double restitution, double static_friction,
                                        double rolling_friction);
};

/// β = ln e / √(ln²e + π²); throws InternalError unless 0 < e ≤ 1.
[[nodiscard]] double damping_beta(double restitution);
/// Rayleigh time T_R (s) of a sphere of this radius (m), density (kg/m³) and material.
[[nodiscard]] double rayleigh_time(double radius, double density, double shear_modulus,
                                   double poisson);
/// Elastic Hertz contact duration t_c (s) of a head-on impact at approach speed v (m/s).
[[nodiscard]] double hertz_contact_time(const PairProperties& p, double speed);
/// Elastic Hertz peak overlap δ_max (m) of a head-on impact at approach speed v (m/s).
[[nodiscard]] double hertz_peak_overlap(const PairProperties& p, double speed);

} // namespace drumbeat::sim
