#include "drumbeat/analyzer/grid.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>

namespace drumbeat::analyzer {

std::string GridSpec::label() const {
    const std::string ax = axial ? fmt::format("x{}x{}", n, *axial) : "";
    if (kind == GridKind::cylindrical) {
        return fmt::format("cyl:{}x{}{}", n, n_theta == 0 ? 4 * n : n_theta,
                           axial ? fmt::format("x{}", *axial) : "");
    }
    return fmt::format("{}{}", n, ax);
}

Grid::Grid(const GridSpec& spec, double diameter, double length)
    : m_spec(spec), m_diameter(diameter), m_length(length) {
    if (!(diameter > 0.0) || !(length > 0.0) || !std::isfinite(diameter) ||
        !std::isfinite(length)) {
        throw ConfigError("/drum", fmt::format("grid needs a drum with D > 0 and L > 0 (got D = "
                                               "{} m, L = {} m)",
                                               diameter, length));
    }
    if (spec.n < 1) {
        throw ConfigError(
            "/grid/n", fmt::format("grid {}: N = {} cells; allowed: N >= 1", spec.label(), spec.n));
    }
    if (spec.axial && *spec.axial < 1) {
        throw ConfigError("/grid/axial", fmt::format("grid {}: N' = {}; allowed: N' >= 1",
                                                     spec.label(), *spec.axial));
    }
    if (spec.n_theta < 0) {
        throw ConfigError("/grid/n_theta",
                          fmt::format("grid {}: N_theta = {}; allowed: >= 0 (0 = 4N)", spec.label(),
                                      spec.n_theta));
    }
    if (!(spec.tolerance >= 0.0)) {
        throw ConfigError("/grid/tolerance",
                          fmt::format("grid tolerance {} m; allowed: >= 0", spec.tolerance));
    }
    const long long nz =
        spec.axial ? *spec.axial
                   : std::max(1LL, std::llround(length * static_cast<double>(spec.n) / diameter));
    m_ni = spec.n;
    m_nj =
        spec.kind == GridKind::cartesian ? spec.n : (spec.n_theta == 0 ? 4 * spec.n : spec.n_theta);
    const long long cells = static_cast<long long>(m_ni) * m_nj * nz;
    if (nz > std::numeric_limits<int>::max() ||
        cells > std::numeric_limits<std::int32_t>::max() - 2) {
        throw ConfigError("/grid", fmt::format("grid {} has {} cells; allowed: at most 2^31 - 3",
                                               spec.label(), cells));
    }
    m_nz = static_cast<int>(nz);
    m_x0 = -0.5 * diameter;
    m_h = spec.kind == GridKind::cartesian ? diameter / m_ni : 0.5 * diameter / m_ni;
    m_hz = length / m_nz;
    m_inv_h = 1.0 / m_h;
    m_inv_hz = 1.0 / m_hz;
    m_tol_h = spec.tolerance * m_inv_h;
    m_tol_z = spec.tolerance * m_inv_hz;
}

std::int32_t Grid::cylindrical_cell(double x, double y, int k) const noexcept {
    const int i = bin(std::hypot(x, y) * m_inv_h, m_ni, m_tol_h);
    if (i < 0) {
        return kOutside;
    }
    double theta = std::atan2(y, x);
    if (theta < 0.0) {
        theta += 2.0 * std::numbers::pi;
    }
    int j = static_cast<int>(theta * (static_cast<double>(m_nj) / (2.0 * std::numbers::pi)));
    j = std::clamp(j, 0, m_nj - 1);
    return index(i, j, k);
}

std::optional<std::string> Grid::size_warning(double media_diameter) const {
    if (!(media_diameter > 0.0)) {
        return std::nullopt;
    }
    const double ratio = m_h / media_diameter;
    if (ratio >= 1.5 && ratio <= 2.0) {
        return std::nullopt;
    }
    return fmt::format("grid {}: cell size {:.4g} m is {:.3g} x the media diameter {:.4g} m; the "
                       "paper recommends 1.5-2 x (N = {:.3g}-{:.3g} for this drum)",
                       m_spec.label(), m_h, ratio, media_diameter,
                       (m_spec.kind == GridKind::cartesian ? m_diameter : 0.5 * m_diameter) /
                           (2.0 * media_diameter),
                       (m_spec.kind == GridKind::cartesian ? m_diameter : 0.5 * m_diameter) /
                           (1.5 * media_diameter));
}

} // namespace drumbeat::analyzer
