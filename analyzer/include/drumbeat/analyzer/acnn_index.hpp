#pragma once
/// @file acnn_index.hpp
/// Axial segregation index SI(t) from frames: the ACNN of Huang et al. (2021) as reconstructed
/// in docs/PHYSICS.md §7, oriented 1 = segregated, 0 = mixed (see docs/ANALYSIS.md).
///
/// R1 (default, slab-weighted axial-centre distance). Slabs k = 0…N'−1 of the grid's z layers,
/// centres z_k, z_c = L/2, d_k = |z_k − z_c|; V_Xk = volume of species X (media M, abrasive A)
/// with centre in slab k; V = Σ_k (V_Mk + V_Ak); φ̄ = V_M/V;
///   𝓛 = |Σ_k w_k (φ_k − φ̄) d_k| = |Σ_k (V_Mk − φ̄ (V_Mk + V_Ak)) d_k| / V     (m)
/// R2 (axial nearest unlike neighbour): for each particle the axial distance |z_p − z_q| to the
/// nearest particle q of the other species in the same (i, j) column of the grid;
///   𝓛 = Σ_p V_p δ_p / Σ_p V_p over particles whose column holds the other species.
/// Both: L_now = 𝓛(actual labels); relabelling permutes the particles (species with their own
/// volume) over the fixed positions. L_seg: the species farther from z_c (larger volume-weighted
/// mean slab distance D_X) gets the positions with the largest |z − z_c|. L_mix: mean 𝓛 over
/// K random permutations (mt19937_64, fixed seed), or 0 with mix_zero.
///   SI = clip((L_now − L_mix)/(L_seg − L_mix), 0, 1); undefined (nullopt) when L_seg <= L_mix
///   or a species is absent.
/// Particles of role "other" and particles outside the grid are ignored (outside counted).
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/schema/frame.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace drumbeat::analyzer {

enum class AcnnMethod : std::uint8_t { r1, r2 };

/// The most random relabellings K one evaluation may ask for (`si --repeats`, the service's
/// "repeats"): one cap for the CLI and the service.
inline constexpr int kMaxAcnnRepeats = 200;

struct AcnnOptions {
    AcnnMethod method = AcnnMethod::r1;
    GridSpec grid;                 ///< slabs = its z layers; R2 columns = its (i, j) cells
    int repeats = 20;              ///< K random relabellings, 1..kMaxAcnnRepeats
    std::uint64_t seed = 20210716; ///< seed of the relabellings
    bool mix_zero = false;         ///< L_mix = 0 instead of the random mean
};

struct AcnnResult {
    double time = 0.0;                  ///< s, the frame's time
    std::optional<double> si;           ///< the clipped index, in [0, 1]
    std::optional<double> si_unclipped; ///< (L_now − L_mix)/(L_seg − L_mix) before the clip
    double l_now = 0.0;                 ///< m
    double l_seg = 0.0;                 ///< m
    double l_mix = 0.0;                 ///< m
    bool media_outside = true;          ///< media are the species farther from the centre
    std::vector<double> slab_centre;    ///< z_k, m
    std::vector<std::optional<double>> media_fraction; ///< φ_k (volume), nullopt for empty slabs
    std::size_t particles = 0;                         ///< media + abrasive particles used
    std::size_t outside = 0; ///< media + abrasive particles outside the grid
};

class AcnnIndex {
public:
    /// Throws ConfigError for repeats outside 1..kMaxAcnnRepeats, a non-Cartesian grid with R2,
    /// or a bad grid.
    AcnnIndex(const schema::RunMeta& meta, AcnnOptions options);

    /// Throws SchemaMismatch unless the frame matches the particle table.
    [[nodiscard]] AcnnResult evaluate(const schema::Frame& frame) const;

    [[nodiscard]] const Grid& grid() const noexcept { return m_grid; }

private:
    struct Placed {
        double z; ///< m
        double d; ///< |z_slab − z_c| (R1) — slab centre distance
        int slab;
        std::int32_t column;
    };
    struct Body {
        bool media;
        double volume;
    };
    [[nodiscard]] double measure(const std::vector<Placed>& at, const std::vector<Body>& bodies,
                                 const std::vector<std::size_t>& perm, double phi_bar,
                                 const std::vector<std::vector<std::size_t>>& columns) const;

    AcnnOptions m_options;
    ParticleGroups m_particles;
    Grid m_grid;
};

[[nodiscard]] nlohmann::json to_json(const AcnnResult& result);

} // namespace drumbeat::analyzer
