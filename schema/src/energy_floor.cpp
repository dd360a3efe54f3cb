#include "drumbeat/schema/energy_floor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace drumbeat::schema {

EnergyFloors energy_floors(const RunMeta& meta) {
    constexpr double kSpeedFloor = 1.0; // m/s
    double m_max = 0.0;
    for (const SpeciesInfo& s : meta.species) {
        const double d = s.diameter;
        m_max = std::max(m_max, s.density * std::numbers::pi * d * d * d / 6.0);
    }
    const double v_ref =
        std::max(std::abs(meta.drum_speed) * meta.drum_diameter / 2.0, kSpeedFloor);
    const double e_ref = 0.5 * m_max * v_ref * v_ref;
    if (!std::isfinite(e_ref)) {
        return {};
    }
    return {-e_ref, -e_ref};
}

} // namespace drumbeat::schema
