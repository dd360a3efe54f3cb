#pragma once
/// @file repose_angle.hpp
/// Dynamic angle of repose of the bed in a rotating drum, per frame, by two independent
/// estimators (docs/ANALYSIS.md):
///
/// 1. centroid: the bed fills a circular segment of the cross-section whose chord is the free
///    surface; the segment's centroid lies on the line through the drum axis perpendicular to the
///    chord. With (x̄, ȳ) the volume-weighted mean position of the particles in the drum's
///    cross-section (axis at the origin, gravity −y), the surface is inclined by
///        α_c = atan2(x̄, −ȳ)   (rad; > 0 when the bed is lifted on the +x side)
///    It uses every particle, so a few particles in flight barely move it; it assumes a flat
///    surface (rolling regime) and a bed that does not reach the drum axis.
/// 2. surface: the cross-section is cut into columns of width w (default 2 × the largest
///    particle diameter) across x; in each column with at least `min_column` particles the
///    surface height is the mean y of its `top` highest particle centres; columns whose surface
///    point lies within `wall_margin` (default 2 × the largest diameter) of the drum wall are
///    dropped (the toe and shoulder bend the surface). A least-squares line through the
///    remaining points gives α_s = atan(slope). Undefined (nullopt) with fewer than 3 columns.
///
/// Only particles with axial position z in [z_lo, z_hi] are used (default: the middle 80 % of
/// the drum, away from the end caps that slow the bed), and only those inside the drum.
/// Angles are reported in degrees, positive when the surface rises towards +x, i.e. for a drum
/// turning counter-clockwise about +z (ω > 0) seen from +z.
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/schema/frame.hpp"

#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace drumbeat::analyzer {

/// The most surface-fit columns across the drum (D / column width).
inline constexpr std::size_t kMaxReposeColumns = 100'000;

struct ReposeOptions {
    double z_lo_fraction = 0.1; ///< of L
    double z_hi_fraction = 0.9; ///< of L
    double column_width = 0;    ///< m; 0 = 2 × the largest particle diameter
    double wall_margin = 0;     ///< m; 0 = 2 × the largest particle diameter
    int top = 3;                ///< highest particles averaged per column
    int min_column = 5;         ///< particles a column needs to count
};

struct ReposeAngle {
    double time = 0;                 ///< s
    std::size_t particles = 0;       ///< particles used
    std::optional<double> centroid;  ///< α_c, degrees
    std::optional<double> surface;   ///< α_s, degrees
    std::size_t surface_columns = 0; ///< columns in the fit
};

class ReposeAngleEstimator {
public:
    /// Throws ConfigError for a drum without finite D > 0 and L > 0, z fractions outside
    /// 0 <= lo < hi <= 1, a negative or infinite width or margin, a width giving more than
    /// kMaxReposeColumns columns across the drum, top < 1 or min_column < top.
    ReposeAngleEstimator(double diameter, double length, const ParticleGroups& particles,
                         ReposeOptions options = {});

    [[nodiscard]] ReposeAngle measure(const schema::Frame& frame) const;

private:
    double m_radius;
    double m_length;
    std::vector<double> m_volume;
    double m_max_diameter;
    ReposeOptions m_options;
    std::size_t m_columns = 1;
};

[[nodiscard]] nlohmann::json to_json(const std::vector<ReposeAngle>& angles);

} // namespace drumbeat::analyzer
