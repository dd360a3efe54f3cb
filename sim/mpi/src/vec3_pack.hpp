#pragma once
/// Vec3 into and out of a message buffer of doubles (the ghost exchange, the rebuild's regions).
#include "drumbeat/sim/particle_state.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <cstddef>

namespace drumbeat::sim {

inline void put_vec3(double* out, const Vec3& a) {
    out[0] = a.x();
    out[1] = a.y();
    out[2] = a.z();
}

inline Vec3 get_vec3(const double* in) {
    return {in[0], in[1], in[2]};
}

/// x, v and ω of a particle: 9 doubles.
inline constexpr std::size_t kParticleState = 9;

/// x, v and ω of particle i into out[0, 9).
inline void put_state(double* out, const ParticleState& p, std::size_t i) {
    put_vec3(out, p.x[i]);
    put_vec3(out + 3, p.v[i]);
    put_vec3(out + 6, p.w[i]);
}

/// x, v and ω of particle i from in[0, 9).
inline void get_state(const double* in, ParticleState& p, std::size_t i) {
    p.x[i] = get_vec3(in);
    p.v[i] = get_vec3(in + 3);
    p.w[i] = get_vec3(in + 6);
}

} // namespace drumbeat::sim
