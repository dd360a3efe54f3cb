#pragma once
/// @file rrte.hpp
/// Regional relative total energy (RRTE) maps, docs/DESIGN.md §6 and docs/PHYSICS.md §5.
///
/// From the regional total energy E_ijz of a window [t0, t1) (RegionTotals::energy):
///   radial map  R_ij = Σ_z E_ijz / (N_obj(i, j) · T)
///   axial map   A_iz = Σ_j E_ijz / (N_obj(i, z) · T)
///   total RRTE  = Σ_ijz E_ijz / (N_run · T)
/// N_obj by `normalize`:
///   region — time-averaged number of media + abrasive particles in that map cell over the F
///            frames inside the window: N_obj(i, j) = Σ_z occupancy_ijz / F (axial: Σ_j). A cell
///            with N_obj < min_particles (or F = 0) is undefined (nullopt, JSON null).
///   run    — N_run, all media + abrasive particles of the run.
///   none   — 1 (the map holds J, or J/s; the map sums to the window's selected energy / T).
/// T by `time_norm`: duration — T = t1 − t0 (RRTE in W per particle); frames — T = F, the
/// number of frames in the window (the paper's N_Δt; J per particle per frame; F = 0 makes
/// every value undefined). With normalize none, Σ over either map · T = RrteResult::energy.
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/region_accumulator.hpp"

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::analyzer {

enum class Normalize : std::uint8_t { region, run, none };
enum class TimeNorm : std::uint8_t { duration, frames };

[[nodiscard]] std::string to_string(Normalize n);
[[nodiscard]] std::string to_string(TimeNorm t);
/// Parse "region|run|none" / "duration|frames"; throw ConfigError naming `option`.
[[nodiscard]] Normalize parse_normalize(const std::string& text,
                                        const std::string& option = "--normalize");
[[nodiscard]] TimeNorm parse_time_norm(const std::string& text,
                                       const std::string& option = "--time-norm");

struct RrteOptions {
    Normalize normalize = Normalize::region;
    TimeNorm time_norm = TimeNorm::duration;
    double min_particles = 1.0; ///< region normalisation threshold (particles), > 0
};

using MapRows = std::vector<std::vector<std::optional<double>>>;

/// Maps 1:1 onto the `rrte` JSON of docs/DESIGN.md §7 (plus a few extra fields).
struct RrteResult {
    GridSpec grid;
    int n = 0;     ///< cells along i (and j for Cartesian)
    int n_j = 0;   ///< cells along j (θ sectors for cylindrical)
    int axial = 0; ///< N'
    TimeWindow window;
    std::vector<std::string> pairs;
    std::uint64_t events = 0; ///< selected events inside the grid
    double energy = 0.0;      ///< J, Σ of those events' energies
    std::optional<double> total_rrte;
    MapRows radial;    ///< n rows (i) of n_j values (j)
    MapRows axial_map; ///< n rows (i) of axial values (z)
    Normalize normalize = Normalize::region;
    TimeNorm time_norm = TimeNorm::duration;
    double min_particles = 1.0;
    std::uint64_t frames = 0;           ///< frames in the window
    std::optional<double> time_divisor; ///< T (s or frames), nullopt if 0
    std::size_t run_particles = 0;      ///< N_run
    std::uint64_t outside_events = 0;
    double outside_energy = 0.0;
};

/// The 3-D field behind the maps, one value per grid cell in Grid's flat order
/// ((i·n_j + j)·n_z + k): what `rrte --format h5` exports for ParaView (docs/ANALYZER_CLI.md).
struct RrteField {
    std::vector<double> energy;        ///< E_ijz, J
    std::vector<std::uint64_t> events; ///< selected events per cell
    std::vector<double> particles;     ///< time-averaged particles in the cell (NaN if F = 0)
    std::vector<double> rrte;          ///< E_ijz / (N_obj(i, j, z) · T) by the result's
                                       ///< normalisation; NaN where undefined
};

/// Throws ConfigError("--min-particles") unless options.min_particles > 0.
[[nodiscard]] RrteResult compute_rrte(const RegionTotals& totals, const Grid& grid,
                                      const std::vector<std::string>& pair_names,
                                      std::size_t run_particles, const RrteOptions& options);

[[nodiscard]] nlohmann::json to_json(const RrteResult& result);

/// The per-cell field of `result` (computed from the same totals): the region normalisation
/// uses each cell's own time-averaged particle count, with the same threshold as the maps.
[[nodiscard]] RrteField compute_rrte_field(const RegionTotals& totals, const RrteResult& result);

/// One point of the total-RRTE time series (sliding windows).
struct TotalRrtePoint {
    TimeWindow window;
    std::uint64_t events = 0;
    double energy = 0.0; ///< J
    std::optional<double> total_rrte;
};

/// Total RRTE of every window of `accumulator` on grid `grid` (use a 1×1×1 grid when only the
/// series is wanted).
[[nodiscard]] std::vector<TotalRrtePoint> total_rrte_series(const RegionAccumulator& accumulator,
                                                            std::size_t grid, TimeNorm time_norm);

[[nodiscard]] nlohmann::json to_json(const std::vector<TotalRrtePoint>& series);

} // namespace drumbeat::analyzer
