#pragma once
/// @file drum_filler.hpp
/// Initial filling of the drum (docs/DESIGN.md §4 "Filling"): random, non-overlapping, well-mixed
/// placement of spheres of several species, which then settle under gravity.
///
/// Geometry (docs/DESIGN.md §7): drum of inner diameter D and length L, axis along +z from z = 0 to
/// z = L through x = y = 0, gravity −y. A sphere of diameter d with centre p is accepted when
///     √(p_x² + p_y²) <= D/2 − d/2 − c,   d/2 + c <= p_z <= L − d/2 − c,   p_y <= h,
/// and for every sphere q already placed  |p − q| >= (d_p + d_q)/2 + c,
/// with c the clearance (default 2 % of the largest diameter).
///
/// Region. Centres are drawn uniformly in the circular segment y <= h of the drum, h chosen so
/// that the segment's volume A(h)·L, A(h) = R² acos(−h/R) + h √(R² − h²), is `region_factor`
/// (default 3) times the solid volume, clamped to the whole drum (h <= R). This limits the fall
/// height while random sequential addition stays well below its jamming limit (~0.38 solid
/// fraction for one size). When a sphere fails `attempts_per_sphere` draws, h is raised by 5 %
/// of D (up to R) and the count of failures restarts; once h = R a sphere that fails
/// `attempts_at_full_drum` draws ends the fill with ConfigError("/composition/fill_fraction").
///
/// Order. Spheres are inserted largest diameter first (hardest to place); species of equal
/// diameter are interleaved by a random shuffle. Positions are uniform in the region for every
/// species, so the mix is well mixed in distribution. The output is NOT shuffled: it lists the
/// spheres in insertion order (descending diameter); sort it spatially (spatial_order.hpp)
/// before simulating if locality matters.
///
/// Reproducibility. All randomness comes from one std::mt19937_64 seeded with `seed`, whose
/// output sequence is fixed by the C++ standard. Uniform doubles are made here as
/// (g() >> 11)·2^−53 and shuffles use a rejection-sampled index, not std::uniform_real_distribution
/// or std::shuffle (whose results are implementation-defined), so the fill is identical across
/// standard libraries and platforms with IEEE doubles (std::acos/sqrt in computing h aside:
/// h is only used as a bound).
///
/// Cost. Overlap tests use a cell grid of edge d_max + c (one linked list per cell), so each
/// draw tests only the 27 neighbouring cells, and a fill costs about linear time in the number of
/// spheres (neighbour_bench measures it).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace drumbeat::schema {
struct Scene;
}

namespace drumbeat::sim {

struct Placement {
    int species;              ///< index into the diameters/counts given to fill()
    Eigen::Vector3d position; ///< m, sphere centre
};

struct FillOptions {
    /// Gap (m) between spheres and from the walls; empty = 2 % of the largest diameter.
    std::optional<double> clearance;
    /// Initial region volume / solid volume (> 1).
    double region_factor = 3.0;
    /// Draws per sphere before the region is raised.
    std::size_t attempts_per_sphere = 2000;
    /// Draws per sphere with the region already the whole drum before giving up.
    std::size_t attempts_at_full_drum = 20000;
};

class DrumFiller {
public:
    DrumFiller() = default;
    explicit DrumFiller(FillOptions options) : m_options(std::move(options)) {}

    /// Places counts[s] spheres of diameters[s] (m) for every species s in a drum of diameter D
    /// and length L (m), reproducibly from `seed`. Throws ConfigError for invalid sizes
    /// ("/drum/diameter", "/drum/length", "/species/<s>/diameter", "/composition") and
    /// ConfigError("/composition/fill_fraction", ...) when not everything can be placed.
    [[nodiscard]] std::vector<Placement> fill(double D, double L,
                                              const std::vector<double>& diameters,
                                              const std::vector<std::size_t>& counts,
                                              std::uint64_t seed) const;

    /// fill() for a scene's drum, its species' counts (schema::SceneFigures) and its seed: the
    /// placement drumbeat-sim starts from when the scene lists no particles.
    [[nodiscard]] std::vector<Placement> fill(const schema::Scene& scene) const;

    [[nodiscard]] const FillOptions& options() const { return m_options; }

    /// Height h (m) of the segment y <= h of a circle of radius R whose area is `area`
    /// (clamped to [−R, R]); the inverse of A(h) above, by bisection.
    [[nodiscard]] static double segment_height(double R, double area);
    /// Area (m²) of the segment y <= h of a circle of radius R.
    [[nodiscard]] static double segment_area(double R, double h);

private:
    FillOptions m_options;
};

} // namespace drumbeat::sim
