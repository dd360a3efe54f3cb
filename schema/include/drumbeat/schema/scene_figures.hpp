#pragma once
/// @file scene_figures.hpp
/// SceneFigures: the numbers derived from a Scene that `drumbeat-sim --check` prints and the
/// engine uses (docs/PHYSICS.md §1, §2.1, §2.6, §3). SI units.
///
///   Particle counts (random fill): bed = F·V_drum (V_drum = πD²L/4); solids = φ·bed; species s
///     gets solids·share_s, count_s = round(V_s / (π d_s³/6)). Explicit list: its counts.
///   Stiffness: G_used = G_true·scale for every material (scale = G_stiff / G_true(ref material));
///     E = 2G(1+ν).
///   Rayleigh time (per species, particle material, G_used):
///     T_R = π R √(ρ/G) / (0.1631ν + 0.8766); the scene's T_R is the minimum over species.
///   Time step: Δt = step (explicit) or step_fraction·T_R.
///   Pairs (species–species and species–wall, pair-table order):
///     1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j,  1/G* = (2−ν_i)/G_i + (2−ν_j)/G_j,
///     1/R* = 1/R_i + 1/R_j, 1/m* = 1/m_i + 1/m_j (wall: R* = R_i, m* = m_i, drum material);
///     β = ln e / √(ln²e + π²);
///     Hertz contact time t_c = 2.8682 (m*²/(R* E*² v))^(1/5), steps per contact t_c/Δt;
///     peak overlap δ_max = (15 m* v² / (16 E* √R*))^(2/5), as a fraction of the smaller radius.
///   Impact speed v: the caller's, else max(ω D/2, 1 m/s).
///   Froude ω²(D/2)/g; critical speed (60/2π)√(2g/(D − d_max)) rpm.
///   Estimates (labelled so): events/s = N·(contacts per particle)/segment_interval, i.e. every
///     contact of a dense bed (coordination 6 → 3 contacts per particle) emits one segment event
///     per segment interval; short impacts add to this. File size = events·40 B + frames·N·24 B.
///   Limits (ConfigError at the key to change): at most kMaxParticles particles (per species and
///     in all); at most kMaxSteps steps for the duration and for the settle time (random fill).
///   Warnings: steps per contact < 15; overlap > 5 % of the smaller radius; a species with a
///     positive share but zero particles; g = 0 with a rotating drum.
#include "drumbeat/schema/scene.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::schema {

struct SpeciesFigures {
    std::string name;
    std::size_t count = 0;
    double radius = 0;        ///< m
    double mass = 0;          ///< kg, one particle
    double rayleigh_time = 0; ///< s
};

struct PairFigures {
    std::string name; ///< pair-table name ("abrasive-media", "media-wall")
    int first = -1;
    int second = -1; ///< species index or kWallSpecies
    double restitution = 0;
    double beta = 0;
    double e_star = 0;            ///< Pa
    double g_star = 0;            ///< Pa
    double r_star = 0;            ///< m
    double m_star = 0;            ///< kg
    double contact_time = 0;      ///< s, Hertz, elastic, at the impact speed
    double steps_per_contact = 0; ///< contact_time / Δt
    double peak_overlap = 0;      ///< m, elastic, at the impact speed
    double overlap_fraction = 0;  ///< peak_overlap / smaller particle radius
};

class SceneFigures {
public:
    static constexpr double kMinStepsPerContact = 15.0;
    static constexpr double kMaxOverlapFraction = 0.05;
    static constexpr double kContactsPerParticle = 3.0;    ///< assumption of the event estimate
    static constexpr double kBytesPerFrameParticle = 24.0; ///< f4 position + f4 velocity
    /// The most particles a scene may have (docs/SCENE_FORMAT.md): particle ids are u32 with
    /// 0xFFFFFFFF for the wall, and the neighbour list's pair slots are i32 (about 10 pairs per
    /// particle with the skin), so 1e8 particles keep both well inside their ranges.
    static constexpr std::uint64_t kMaxParticles = 100'000'000;
    /// The most time steps for time.duration, and for time.settle_time (a random fill settles
    /// first). 1e12 steps is ten days at a million steps per second, and keeps step × Δt exact.
    static constexpr std::uint64_t kMaxSteps = 1'000'000'000'000;
    /// Memory of a run per particle, for the memory check: a settling bed of 15000 particles
    /// (paper-F10-n40, 1 thread) peaks at about 3.6 KB per particle above the program's 13 MB
    /// (arrays, neighbour list, contact history, vector growth); rounded up to 8 KB for more
    /// threads, the output buffers and a denser contact network.
    static constexpr double kRunBytesPerParticle = 8192.0;

    /// `impact_speed` in m/s; default max(ω D/2, 1 m/s).
    explicit SceneFigures(const Scene& scene, std::optional<double> impact_speed = std::nullopt);

    // Formulas, exposed for tests and the engine.
    [[nodiscard]] static double rayleigh_time(double radius, double density, double shear_modulus,
                                              double poisson);
    [[nodiscard]] static double hertz_contact_time(double m_star, double r_star, double e_star,
                                                   double speed);
    [[nodiscard]] static double hertz_peak_overlap(double m_star, double r_star, double e_star,
                                                   double speed);
    [[nodiscard]] static double beta(double restitution);
    [[nodiscard]] static double young_modulus(double shear_modulus, double poisson);
    /// E* = 1 / ((1 − ν1²)/E1 + (1 − ν2²)/E2) from the shear moduli and Poisson ratios (Pa).
    [[nodiscard]] static double effective_young(double g1, double nu1, double g2, double nu2);
    /// G* = 1 / ((2 − ν1)/G1 + (2 − ν2)/G2) (Pa), the Mindlin tangential modulus.
    [[nodiscard]] static double effective_shear(double g1, double nu1, double g2, double nu2);

    [[nodiscard]] const std::vector<SpeciesFigures>& species() const noexcept { return m_species; }
    [[nodiscard]] const std::vector<PairFigures>& pairs() const noexcept { return m_pairs; }
    [[nodiscard]] std::size_t total_count() const noexcept { return m_total_count; }
    [[nodiscard]] double total_mass() const noexcept { return m_total_mass; }       ///< kg
    [[nodiscard]] double drum_volume() const noexcept { return m_drum_volume; }     ///< m³
    [[nodiscard]] double solid_volume() const noexcept { return m_solid_volume; }   ///< m³
    [[nodiscard]] double rayleigh_time() const noexcept { return m_rayleigh_time; } ///< s
    [[nodiscard]] double time_step() const noexcept { return m_time_step; }         ///< s
    [[nodiscard]] bool explicit_step() const noexcept { return m_explicit_step; }
    [[nodiscard]] double impact_speed() const noexcept { return m_impact_speed; } ///< m/s
    [[nodiscard]] double stiffness_scale() const noexcept { return m_stiffness_scale; }
    [[nodiscard]] double true_shear_modulus() const noexcept { return m_true_g; } ///< Pa, ref
    [[nodiscard]] double used_shear_modulus() const noexcept { return m_used_g; } ///< Pa, ref
    [[nodiscard]] const std::string& stiffness_material() const noexcept { return m_stiff_mat; }
    [[nodiscard]] std::uint64_t steps_for_duration() const noexcept { return m_steps; }
    [[nodiscard]] std::uint64_t steps_for_settling() const noexcept { return m_settle_steps; }
    [[nodiscard]] double froude() const noexcept { return m_froude; } ///< NaN when g = 0
    [[nodiscard]] double critical_rpm() const noexcept { return m_critical_rpm; } ///< NaN if g = 0
    /// The pair with the fewest steps per contact.
    [[nodiscard]] const PairFigures& worst_pair() const;
    [[nodiscard]] double estimated_events_per_second() const noexcept { return m_events_per_s; }
    [[nodiscard]] double estimated_file_bytes() const noexcept { return m_file_bytes; }
    [[nodiscard]] std::size_t frame_count() const noexcept { return m_frames; }
    [[nodiscard]] const std::vector<std::string>& warnings() const noexcept { return m_warnings; }
    /// total_count() × kRunBytesPerParticle (B).
    [[nodiscard]] double estimated_run_bytes() const noexcept;
    /// Throws ConfigError (at /composition/fill_fraction, or /particles for an explicit list)
    /// when estimated_run_bytes() exceeds `available_bytes`, naming both figures.
    void check_memory(double available_bytes) const;

private:
    void count_particles(const Scene& scene);
    void pair_figures(const Scene& scene);
    void estimates(const Scene& scene);
    void check_steps(const Scene& scene) const;

    std::vector<SpeciesFigures> m_species;
    std::vector<PairFigures> m_pairs;
    std::size_t m_total_count = 0;
    bool m_random_fill = true;
    double m_total_mass = 0;
    double m_drum_volume = 0;
    double m_solid_volume = 0;
    double m_rayleigh_time = 0;
    double m_time_step = 0;
    bool m_explicit_step = false;
    double m_impact_speed = 0;
    double m_stiffness_scale = 1;
    double m_true_g = 0;
    double m_used_g = 0;
    std::string m_stiff_mat;
    std::uint64_t m_steps = 0;
    std::uint64_t m_settle_steps = 0;
    double m_froude = 0;
    double m_critical_rpm = 0;
    double m_events_per_s = 0;
    double m_file_bytes = 0;
    std::size_t m_frames = 0;
    std::vector<std::string> m_warnings;
};

} // namespace drumbeat::schema
