#pragma once
/// @file drum_walls.hpp
/// The drum as analytic surfaces: an inner cylinder of radius D/2 about the z axis and two flat
/// end caps at z = 0 and z = L (docs/DESIGN.md §4, §7 frame of reference). All three rotate rigidly
/// at ω about +z, so the wall velocity at a point r is ω ẑ × r (m/s).
///
/// For a sphere of centre x and radius R (m):
///   cylinder   ρ = √(x² + y²), n̂ = (x, y, 0)/ρ, δ = ρ + R − D/2, wall point c = (D/2) n̂ + z ẑ
///   low cap    n̂ = −ẑ, δ = R − z,           c = (x, y, 0)
///   high cap   n̂ = +ẑ, δ = z + R − L,       c = (x, y, L)
/// n̂ points from the particle centre towards the wall (body 1 = particle, body 2 = wall).
#include "drumbeat/sim/vec3.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace drumbeat::sim {

enum class WallKind : std::uint8_t { cylinder = 0, cap_low = 1, cap_high = 2 };
inline constexpr std::size_t kWallCount = 3;

struct WallContact {
    Vec3 normal = Vec3::UnitX(); ///< particle → wall
    double overlap = 0;          ///< m (≤ 0: apart)
    Vec3 point = Vec3::Zero();   ///< m, point on the wall surface (wall velocity and torque)
};

class DrumWalls {
public:
    DrumWalls() = default;
    DrumWalls(double diameter, double length) : m_radius(0.5 * diameter), m_length(length) {}

    [[nodiscard]] double radius() const noexcept { return m_radius; }
    [[nodiscard]] double length() const noexcept { return m_length; }

    [[nodiscard]] WallContact contact(WallKind wall, const Vec3& x, double r) const {
        WallContact c;
        switch (wall) {
        case WallKind::cylinder: {
            const double rho = std::sqrt(x.x() * x.x() + x.y() * x.y()); // no overflow here
            const double inv = rho > 0.0 ? 1.0 / rho : 0.0;
            c.normal = rho > 0.0 ? Vec3(x.x() * inv, x.y() * inv, 0.0) : Vec3(Vec3::UnitX());
            c.overlap = rho + r - m_radius;
            c.point = m_radius * c.normal + Vec3(0.0, 0.0, x.z());
            break;
        }
        case WallKind::cap_low:
            c.normal = -Vec3::UnitZ();
            c.overlap = r - x.z();
            c.point = Vec3(x.x(), x.y(), 0.0);
            break;
        case WallKind::cap_high:
            c.normal = Vec3::UnitZ();
            c.overlap = x.z() + r - m_length;
            c.point = Vec3(x.x(), x.y(), m_length);
            break;
        }
        return c;
    }

    /// Whether the centre x lies inside the drum (on the surface counts as inside).
    [[nodiscard]] bool contains(const Vec3& x) const {
        return x.x() * x.x() + x.y() * x.y() <= m_radius * m_radius && x.z() >= 0.0 &&
               x.z() <= m_length;
    }

    /// Wall velocity ω ẑ × r at point r for drum speed omega (rad/s).
    [[nodiscard]] static Vec3 velocity(double omega, const Vec3& r) {
        return Vec3(-omega * r.y(), omega * r.x(), 0.0);
    }

private:
    double m_radius = 0;
    double m_length = 0;
};

} // namespace drumbeat::sim
