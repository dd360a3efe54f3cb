#pragma once
/// @file hertz_normal.hpp
/// Hertz normal contact with EDEM (Tsuji-form) damping (docs/PHYSICS.md §2.2).
///
///   elastic force      F_n^e = k_H δ^{3/2},  k_H = (4/3) E* √R*                N
///   normal stiffness   S_n   = 2 E* √(R* δ)                                      N/m
///   damping            F_n^d = −c_n v_n,  c_n = −2 √(5/6) β √(S_n m*)            N, N·s/m
///   stored energy      U_n   = (2/5) k_H δ^{5/2} = (8/15) E* √R* δ^{5/2}         J
/// δ = overlap (m, > 0 in contact), v_n = n̂·v_rel (m/s, > 0 while separating). The force on the
/// second body is (F_n^e + F_n^d) n̂. Tension (F_n < 0) is allowed while δ > 0 by default, which
/// recovers the input restitution exactly for this damping form; `clamp_tension` clamps F_n ≥ 0
/// (docs/PHYSICS.md §3 table: e is then biased up).
///
/// force() is the form the contact law evaluates (contact_model.hpp, both lane types): the
/// coefficients from s = √δ and q = δ^{1/4} and the per-pair constants k_H and cn_quarter
/// (contact_properties.hpp), δ = 0 when apart (then both forces are 0).
#include "drumbeat/sim/contact_properties.hpp"

#include <cmath>

namespace drumbeat::sim {

struct HertzNormal {
    struct Force {
        double elastic = 0; ///< F_n^e, N
        double damping = 0; ///< F_n^d, N
    };
    /// F_n^e = k_H δ s, F_n^d = −(cn_quarter q) v_n (0 when not touching; with clamp_tension
    /// F_n^d ≥ −F_n^e).
    [[nodiscard, gnu::always_inline]] static Force force(double k_hertz, double cn_quarter,
                                                         double delta, double root, double quarter,
                                                         double v_n, bool touching,
                                                         bool clamp_tension) {
        const double elastic = k_hertz * delta * root;
        const double free = -(cn_quarter * quarter) * v_n;
        const double clamped = clamp_tension & (elastic + free < 0.0) ? -elastic : free;
        return {elastic, touching ? clamped : 0.0};
    }
    [[nodiscard]] static double elastic_force(const PairProperties& p, double overlap) {
        return p.k_hertz * overlap * std::sqrt(overlap);
    }
    [[nodiscard]] static double stiffness(const PairProperties& p, double overlap) {
        return 2.0 * p.e_star * std::sqrt(p.r_star * overlap);
    }
    [[nodiscard]] static double damping_coefficient(const PairProperties& p, double overlap) {
        constexpr double two_sqrt_5_6 = 1.8257418583505538; // 2√(5/6)
        return -two_sqrt_5_6 * p.beta * std::sqrt(stiffness(p, overlap) * p.m_star);
    }
    [[nodiscard]] static double elastic_energy(const PairProperties& p, double overlap) {
        return 0.4 * p.k_hertz * overlap * overlap * std::sqrt(overlap);
    }
};

} // namespace drumbeat::sim
