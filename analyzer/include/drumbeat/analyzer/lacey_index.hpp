#pragma once
/// @file lacey_index.hpp
/// Lacey mixing index from one frame on a Cartesian or cylindrical grid (docs/PHYSICS.md §6).
///
/// Tracer = media; composition of cell c: x_c = V_Mc / V_c (volume fraction); n_c = particles
/// (media + abrasive) with centre in c. Cells with n_c >= n_min are kept. For a section (the
/// whole drum, or one radial section = one z layer of the grid):
///   p   = V_M / V over all media + abrasive particles of the section (kept cells or not); q = 1 −
///   p S²  = Σ_c w_c (x_c − p)² / Σ_c w_c over kept cells, w_c = n_c (default) or 1 σ₀² = p q
///   (fully segregated) σ_r² = p q (p w_q + q w_p) / W                (random, two sizes, Poole et
///   al.)
///          w_p, w_q = mean volume of one media / one abrasive particle of the run,
///          W = mean V_c of the kept cells
///   M   = (σ₀² − S²) / (σ₀² − σ_r²)               (0 segregated, ≈ 1 random; may exceed 1)
/// M is undefined (nullopt) with no kept cell, p ∈ {0, 1}, or σ₀² <= σ_r².
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/schema/frame.hpp"

#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace drumbeat::analyzer {

struct LaceyOptions {
    GridSpec grid;
    std::size_t n_min = 5;       ///< particles a cell needs to be kept, >= 1
    bool weight_by_count = true; ///< w_c = n_c (true) or 1
};

struct LaceySection {
    std::optional<double> index; ///< M
    double p = 0.0;
    double s2 = 0.0;
    double sigma0_2 = 0.0;
    double sigmar_2 = 0.0;
    std::size_t cells_kept = 0;
    std::size_t cells_occupied = 0;
    double kept_particle_fraction = 0.0; ///< particles in kept cells / particles of the section
};

struct LaceyResult {
    double time = 0.0;
    LaceySection drum;
    std::vector<LaceySection> sections; ///< one per z layer of the grid
};

class LaceyIndex {
public:
    /// Throws ConfigError for n_min < 1 or a bad grid.
    LaceyIndex(const schema::RunMeta& meta, LaceyOptions options);
    [[nodiscard]] LaceyResult evaluate(const schema::Frame& frame) const;
    [[nodiscard]] const Grid& grid() const noexcept { return m_grid; }

private:
    struct CellSums {
        double v_media = 0.0;
        double v_total = 0.0;
        std::size_t n = 0;
    };
    [[nodiscard]] LaceySection section(const std::vector<const CellSums*>& cells) const;

    LaceyOptions m_options;
    ParticleGroups m_particles;
    Grid m_grid;
    double m_w_media = 0.0;    ///< m³, mean media particle volume
    double m_w_abrasive = 0.0; ///< m³
};

[[nodiscard]] nlohmann::json to_json(const LaceyResult& result);

} // namespace drumbeat::analyzer
