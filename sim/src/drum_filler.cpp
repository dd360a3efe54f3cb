#include "drumbeat/sim/drum_filler.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/schema/scene_figures.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <random>
#include <string>

namespace drumbeat::sim {

namespace {

/// Uniform double in [0, 1) from the top 53 bits (fixed across standard libraries).
double uniform01(std::mt19937_64& g) {
    return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

/// Uniform integer in [0, n), n > 0, without modulo bias (fixed across standard libraries).
std::uint64_t uniform_index(std::mt19937_64& g, std::uint64_t n) {
    const std::uint64_t threshold = (0 - n) % n; // 2^64 mod n
    std::uint64_t r = g();
    while (r < threshold) {
        r = g();
    }
    return r % n;
}

/// Overlap-test grid over the drum's bounding box [−R, R]² × [0, L]; one linked list per cell.
class FillGrid {
public:
    FillGrid(double R, double L, double cell, std::size_t capacity) {
        const double max_cells = 1 << 24;
        auto count = [&](double c) {
            return (std::floor(2.0 * R / c) + 1.0) * (std::floor(2.0 * R / c) + 1.0) *
                   (std::floor(L / c) + 1.0);
        };
        while (count(cell) > max_cells) {
            cell *= 1.25;
        }
        m_cell = cell;
        m_lo = Eigen::Vector3d(-R, -R, 0.0);
        m_dims = {static_cast<std::size_t>(2.0 * R / cell) + 1,
                  static_cast<std::size_t>(2.0 * R / cell) + 1,
                  static_cast<std::size_t>(L / cell) + 1};
        m_head.assign(m_dims[0] * m_dims[1] * m_dims[2], -1);
        m_next.reserve(capacity);
        m_position.reserve(capacity);
        m_diameter.reserve(capacity);
    }

    /// True when a sphere of diameter d at p keeps the clearance c to every stored sphere.
    [[nodiscard]] bool is_free(const Eigen::Vector3d& p, double d, double c) const {
        const auto cc = coords(p);
        for (std::size_t z = (cc[2] == 0 ? 0 : cc[2] - 1); z <= std::min(cc[2] + 1, m_dims[2] - 1);
             ++z) {
            for (std::size_t y = (cc[1] == 0 ? 0 : cc[1] - 1);
                 y <= std::min(cc[1] + 1, m_dims[1] - 1); ++y) {
                for (std::size_t x = (cc[0] == 0 ? 0 : cc[0] - 1);
                     x <= std::min(cc[0] + 1, m_dims[0] - 1); ++x) {
                    for (std::int32_t q = m_head[(z * m_dims[1] + y) * m_dims[0] + x]; q >= 0;
                         q = m_next[static_cast<std::size_t>(q)]) {
                        const auto k = static_cast<std::size_t>(q);
                        const double gap = 0.5 * (d + m_diameter[k]) + c;
                        if ((m_position[k] - p).squaredNorm() < gap * gap) {
                            return false;
                        }
                    }
                }
            }
        }
        return true;
    }

    void insert(const Eigen::Vector3d& p, double d) {
        const auto cc = coords(p);
        const std::size_t cell = (cc[2] * m_dims[1] + cc[1]) * m_dims[0] + cc[0];
        m_next.push_back(m_head[cell]);
        m_head[cell] = static_cast<std::int32_t>(m_position.size());
        m_position.push_back(p);
        m_diameter.push_back(d);
    }

private:
    [[nodiscard]] std::array<std::size_t, 3> coords(const Eigen::Vector3d& p) const {
        std::array<std::size_t, 3> c{};
        for (int a = 0; a < 3; ++a) {
            const double v = std::max(0.0, (p[a] - m_lo[a]) / m_cell);
            c[static_cast<std::size_t>(a)] =
                std::min(static_cast<std::size_t>(v), m_dims[static_cast<std::size_t>(a)] - 1);
        }
        return c;
    }

    double m_cell = 0.0;
    Eigen::Vector3d m_lo;
    std::array<std::size_t, 3> m_dims{};
    std::vector<std::int32_t> m_head;
    std::vector<std::int32_t> m_next;
    std::vector<Eigen::Vector3d> m_position;
    std::vector<double> m_diameter;
};

} // namespace

double DrumFiller::segment_area(double R, double h) {
    const double t = std::clamp(h, -R, R);
    return R * R * std::acos(-t / R) + t * std::sqrt(std::max(0.0, R * R - t * t));
}

double DrumFiller::segment_height(double R, double area) {
    double lo = -R;
    double hi = R;
    if (area >= segment_area(R, R)) {
        return R;
    }
    for (int it = 0; it < 100; ++it) { // A(h) is increasing in h
        const double mid = 0.5 * (lo + hi);
        (segment_area(R, mid) < area ? lo : hi) = mid;
    }
    return hi;
}

std::vector<Placement> DrumFiller::fill(double D, double L, const std::vector<double>& diameters,
                                        const std::vector<std::size_t>& counts,
                                        std::uint64_t seed) const {
    if (!(D > 0.0) || !std::isfinite(D)) {
        throw ConfigError("/drum/diameter", fmt::format("drum diameter {} m; must be > 0", D));
    }
    if (!(L > 0.0) || !std::isfinite(L)) {
        throw ConfigError("/drum/length", fmt::format("drum length {} m; must be > 0", L));
    }
    if (diameters.size() != counts.size()) {
        throw ConfigError("/composition", fmt::format("{} diameters but {} counts; one of each "
                                                      "per species",
                                                      diameters.size(), counts.size()));
    }
    double d_max = 0.0;
    for (const double d : diameters) {
        d_max = std::max(d_max, std::isfinite(d) ? d : 0.0);
    }
    const double c = m_options.clearance.value_or(0.02 * d_max);
    if (!(c >= 0.0) || !std::isfinite(c)) {
        throw ConfigError("", fmt::format("fill clearance {} m; must be finite and >= 0", c));
    }
    const double R = 0.5 * D;
    double solid = 0.0;
    std::size_t total = 0;
    for (std::size_t s = 0; s < diameters.size(); ++s) {
        const double d = diameters[s];
        if (!(d > 0.0) || !std::isfinite(d) || d + 2.0 * c > D || d + 2.0 * c > L) {
            throw ConfigError(fmt::format("/species/{}/diameter", s),
                              fmt::format("diameter {} m; must be > 0 and, with a clearance of "
                                          "{} m on each side, fit in a drum of {} m × {} m",
                                          d, c, D, L));
        }
        solid += static_cast<double>(counts[s]) * std::numbers::pi * d * d * d / 6.0;
        total += counts[s];
    }
    const double drum_volume = std::numbers::pi * R * R * L;
    if (solid > 0.5 * drum_volume) {
        throw ConfigError("/composition/fill_fraction",
                          fmt::format("the spheres' solid volume is {:.1f} % of the drum; random "
                                      "insertion cannot reach more than about 40 % (placed 0 of "
                                      "{}); lower the fill or packing fraction",
                                      100.0 * solid / drum_volume, total));
    }

    std::mt19937_64 g(seed);
    // Insertion order: diameter descending; equal diameters interleaved at random.
    std::vector<std::size_t> by_size(diameters.size());
    for (std::size_t s = 0; s < by_size.size(); ++s) {
        by_size[s] = s;
    }
    std::stable_sort(by_size.begin(), by_size.end(),
                     [&](std::size_t a, std::size_t b) { return diameters[a] > diameters[b]; });
    std::vector<int> sequence;
    sequence.reserve(total);
    for (std::size_t k = 0; k < by_size.size();) {
        const std::size_t first = sequence.size();
        std::size_t e = k;
        for (; e < by_size.size() && diameters[by_size[e]] == diameters[by_size[k]]; ++e) {
            sequence.insert(sequence.end(), counts[by_size[e]], static_cast<int>(by_size[e]));
        }
        for (std::size_t i = sequence.size() - first; i > 1; --i) { // Fisher–Yates
            std::swap(sequence[first + i - 1], sequence[first + uniform_index(g, i)]);
        }
        k = e;
    }

    double h = std::min(R, segment_height(R, m_options.region_factor * solid / L));
    FillGrid grid(R, L, d_max + c, total);
    std::vector<Placement> out;
    out.reserve(total);
    for (const int s : sequence) {
        const double d = diameters[static_cast<std::size_t>(s)];
        const double rc = R - 0.5 * d - c; // radial limit of the centre
        const double z_lo = 0.5 * d + c;   // axial limits of the centre
        const double z_span = L - d - 2.0 * c;
        std::size_t failures = 0;
        for (;;) {
            const double y_top = std::max(std::min(h, rc), -rc + d);
            const double x_half = y_top < 0.0 ? std::sqrt(rc * rc - y_top * y_top) : rc;
            Eigen::Vector3d p;
            do { // uniform in the segment's cross-section (acceptance >= ~2/3)
                p.x() = x_half * (2.0 * uniform01(g) - 1.0);
                p.y() = -rc + (y_top + rc) * uniform01(g);
            } while (p.x() * p.x() + p.y() * p.y() > rc * rc);
            p.z() = z_lo + z_span * uniform01(g);
            if (grid.is_free(p, d, c)) {
                grid.insert(p, d);
                out.push_back({s, p});
                break;
            }
            ++failures;
            if (h < R && failures >= m_options.attempts_per_sphere) {
                h = std::min(R, h + 0.05 * D);
                failures = 0;
            } else if (h >= R && failures >= m_options.attempts_at_full_drum) {
                throw ConfigError(
                    "/composition/fill_fraction",
                    fmt::format("random insertion placed {} of {} spheres: no free spot for a "
                                "sphere of species {} (diameter {} m) after {} attempts in the "
                                "whole drum (solid volume {:.1f} % of the drum, clearance {} m); "
                                "lower the fill or packing fraction",
                                out.size(), total, s, d, failures, 100.0 * solid / drum_volume, c));
            }
        }
    }
    return out;
}

std::vector<Placement> DrumFiller::fill(const schema::Scene& scene) const {
    const schema::SceneFigures figures(scene);
    std::vector<double> diameters;
    std::vector<std::size_t> counts;
    for (std::size_t s = 0; s < scene.species.size(); ++s) {
        diameters.push_back(scene.species[s].diameter);
        counts.push_back(figures.species()[s].count);
    }
    return fill(scene.drum.diameter, scene.drum.length, diameters, counts, scene.seed);
}

} // namespace drumbeat::sim
