#include "drumbeat/analyzer/repose_angle.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <numbers>

namespace drumbeat::analyzer {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

/// Mean and standard deviation of the defined values, or nulls.
nlohmann::json summary(const std::vector<ReposeAngle>& angles,
                       std::optional<double> ReposeAngle::*field) {
    double sum = 0;
    double sq = 0;
    std::size_t n = 0;
    for (const auto& a : angles) {
        if (const auto& v = a.*field) {
            sum += *v;
            sq += *v * *v;
            ++n;
        }
    }
    if (n == 0) {
        return {{"mean", nullptr}, {"std", nullptr}, {"frames", 0}};
    }
    const double mean = sum / static_cast<double>(n);
    const double var = std::max(0.0, sq / static_cast<double>(n) - mean * mean);
    return {{"mean", mean}, {"std", std::sqrt(var)}, {"frames", n}};
}

} // namespace

ReposeAngleEstimator::ReposeAngleEstimator(double diameter, double length,
                                           const ParticleGroups& particles, ReposeOptions options)
    : m_radius(0.5 * diameter), m_length(length), m_max_diameter(0.0), m_options(options) {
    const auto& o = m_options;
    if (!(diameter > 0.0) || !(length > 0.0) || !std::isfinite(diameter) ||
        !std::isfinite(length)) {
        throw ConfigError("/drum", fmt::format("the run's drum has D = {} m, L = {} m; allowed: "
                                               "finite D > 0 and L > 0",
                                               diameter, length));
    }
    if (!(o.z_lo_fraction >= 0.0 && o.z_lo_fraction < o.z_hi_fraction && o.z_hi_fraction <= 1.0)) {
        throw ConfigError("--z-range", fmt::format("axial range {}:{} of L; allowed: 0 <= lo < "
                                                   "hi <= 1",
                                                   o.z_lo_fraction, o.z_hi_fraction));
    }
    if (!(o.column_width >= 0.0) || !std::isfinite(o.column_width)) {
        throw ConfigError("--column-width", fmt::format("{} m; allowed: a finite width >= 0 m "
                                                        "(0: 2 x the largest diameter)",
                                                        o.column_width));
    }
    if (!(o.wall_margin >= 0.0) || !std::isfinite(o.wall_margin)) {
        throw ConfigError("--wall-margin", fmt::format("{} m; allowed: a finite margin >= 0 m "
                                                       "(0: 2 x the largest diameter)",
                                                       o.wall_margin));
    }
    if (o.top < 1 || o.min_column < o.top) {
        throw ConfigError("--top", fmt::format("top {} and min_column {}; allowed: 1 <= top <= "
                                               "min_column",
                                               o.top, o.min_column));
    }
    m_volume.resize(particles.size());
    for (std::size_t p = 0; p < particles.size(); ++p) {
        m_volume[p] = particles.volume(p);
        m_max_diameter =
            std::max(m_max_diameter, 2.0 * std::cbrt(0.75 * m_volume[p] / std::numbers::pi));
    }
    if (particles.size() == 0) {
        throw ConfigError("/particles", "the run holds no particles; an angle of repose needs a "
                                        "bed (a run with at least one particle)");
    }
    if (m_options.column_width == 0.0) {
        m_options.column_width = 2.0 * m_max_diameter;
    }
    if (m_options.wall_margin == 0.0) {
        m_options.wall_margin = 2.0 * m_max_diameter;
    }
    // Checked before measure() sizes its columns (a width of 1e-12 m would ask for 2e11).
    const double columns = std::ceil(diameter / m_options.column_width);
    if (!(columns >= 1.0 && columns <= static_cast<double>(kMaxReposeColumns))) {
        throw ConfigError("--column-width",
                          fmt::format("{} m gives {:.3g} columns across the drum (D = {} m); "
                                      "allowed: 1 to {} columns, a width >= {:.3g} m",
                                      m_options.column_width, columns, diameter, kMaxReposeColumns,
                                      diameter / static_cast<double>(kMaxReposeColumns)));
    }
    m_columns = static_cast<std::size_t>(columns);
}

ReposeAngle ReposeAngleEstimator::measure(const schema::Frame& frame) const {
    frame.validate(m_volume.size());
    ReposeAngle out;
    out.time = frame.time;
    const double z_lo = m_options.z_lo_fraction * m_length;
    const double z_hi = m_options.z_hi_fraction * m_length;
    const double w = m_options.column_width;
    const std::size_t columns = m_columns;
    std::vector<std::vector<double>> heights(columns);
    double vx = 0;
    double vy = 0;
    double vol = 0;
    for (std::size_t p = 0; p < m_volume.size(); ++p) {
        const double x = frame.position[3 * p];
        const double y = frame.position[3 * p + 1];
        const double z = frame.position[3 * p + 2];
        if (!(z >= z_lo && z <= z_hi) || !(x * x + y * y <= m_radius * m_radius)) {
            continue;
        }
        ++out.particles;
        vx += m_volume[p] * x;
        vy += m_volume[p] * y;
        vol += m_volume[p];
        const auto c = std::min(columns - 1, static_cast<std::size_t>((x + m_radius) / w));
        heights[c].push_back(y);
    }
    if (vol > 0 && (vx != 0.0 || vy != 0.0)) {
        out.centroid = std::atan2(vx / vol, -vy / vol) * kDegrees;
    }
    // Surface points and their least-squares line.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    std::size_t n = 0;
    const auto top = static_cast<std::size_t>(m_options.top);
    for (std::size_t c = 0; c < columns; ++c) {
        auto& h = heights[c];
        if (h.size() < static_cast<std::size_t>(m_options.min_column)) {
            continue;
        }
        std::partial_sort(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(top), h.end(),
                          std::greater<>());
        double y = 0;
        for (std::size_t k = 0; k < top; ++k) {
            y += h[k];
        }
        y /= static_cast<double>(top);
        const double x = -m_radius + (static_cast<double>(c) + 0.5) * w;
        if (std::hypot(x, y) > m_radius - m_options.wall_margin) {
            continue;
        }
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        ++n;
    }
    out.surface_columns = n;
    const double dn = static_cast<double>(n);
    const double det = dn * sxx - sx * sx;
    if (n >= 3 && det > 0) {
        out.surface = std::atan((dn * sxy - sx * sy) / det) * kDegrees;
    }
    return out;
}

nlohmann::json to_json(const std::vector<ReposeAngle>& angles) {
    nlohmann::json frames = nlohmann::json::array();
    for (const auto& a : angles) {
        frames.push_back({{"t", a.time},
                          {"particles", a.particles},
                          {"centroid_deg", a.centroid ? nlohmann::json(*a.centroid) : nullptr},
                          {"surface_deg", a.surface ? nlohmann::json(*a.surface) : nullptr},
                          {"surface_columns", a.surface_columns}});
    }
    return {{"frames", frames},
            {"centroid_deg", summary(angles, &ReposeAngle::centroid)},
            {"surface_deg", summary(angles, &ReposeAngle::surface)}};
}

} // namespace drumbeat::analyzer
