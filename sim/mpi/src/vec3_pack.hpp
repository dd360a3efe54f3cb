#pragma once
/// Vec3 into and out of a message buffer of doubles (the ghost exchange, the rebuild's regions).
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

} // namespace drumbeat::sim
