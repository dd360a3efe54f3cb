#pragma once
/// @file stability_error.hpp
/// Thrown by the stability guard when the integration has failed (docs/DESIGN.md §4 "Stability"): a
/// non-finite state, runaway kinetic energy, an overlap beyond the bound, or a particle outside
/// the drum. The message says what, when (time, step), which particle (original id) and what to
/// change. drumbeat-sim maps it to exit code 3.
#include "drumbeat/schema/error.hpp"

#include <cstdint>
#include <string>

namespace drumbeat::sim {

enum class StabilityFailure : std::uint8_t { non_finite, runaway_energy, overlap, escaped };

class StabilityError : public Error {
public:
    StabilityError(StabilityFailure failure, double time, std::uint64_t step,
                   std::int64_t particle_id, const std::string& message)
        : Error(message), m_failure(failure), m_time(time), m_step(step), m_particle(particle_id) {}

    [[nodiscard]] StabilityFailure failure() const noexcept { return m_failure; }
    [[nodiscard]] double time() const noexcept { return m_time; }        ///< s
    [[nodiscard]] std::uint64_t step() const noexcept { return m_step; } ///< step count
    /// Original id of the offending particle (−1 when none is singled out).
    [[nodiscard]] std::int64_t particle_id() const noexcept { return m_particle; }

private:
    StabilityFailure m_failure;
    double m_time;
    std::uint64_t m_step;
    std::int64_t m_particle;
};

} // namespace drumbeat::sim
