#pragma once
/// @file frame.hpp
/// A particle snapshot (`/frames/*`): positions and velocities of all N particles at one time,
/// in the order of the run's particle table (`/particles/species`, `/particles/radius`).
/// Units: time s; position m (lab frame); velocity m/s. Stored as float32 (N×3).
#include <cstddef>
#include <vector>

namespace drumbeat::schema {

class Frame {
public:
    double time = 0.0;
    std::vector<float> position; ///< 3·N values, x y z per particle
    std::vector<float> velocity; ///< 3·N values

    [[nodiscard]] std::size_t particle_count() const noexcept { return position.size() / 3; }
    /// Throws SchemaMismatch unless both arrays hold 3·n values.
    void validate(std::size_t n) const;
};

} // namespace drumbeat::schema
