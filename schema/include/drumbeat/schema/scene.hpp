#pragma once
/// @file scene.hpp
/// The typed scene (docs/DESIGN.md §3 "Scene file", §7): what drumbeat-sim runs. Loaded from JSON
/// by SceneLoader (scene_loader.hpp), which applies defaults and validates every key; derived
/// figures (particle counts, time step, steps per contact) come from SceneFigures.
///
/// Frame of reference (docs/DESIGN.md §7): SI units; drum axis along +z from the end cap at z = 0
/// to z = L through x = y = 0; y vertical up; gravity default (0, −9.81, 0) m/s².
#include "drumbeat/schema/compression.hpp"

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::schema {

using Vec3d = std::array<double, 3>;

struct MaterialSpec {
    std::string name;
    double density = 0;       ///< kg/m³
    double shear_modulus = 0; ///< Pa, the true value (before the stiffness scale)
    double poisson = 0;       ///< −, in (−1, 0.5)
};

struct SpeciesSpec {
    std::string name;    ///< unique; letters, digits, '_' (no '-'; "wall" is reserved)
    double diameter = 0; ///< m
    int material = -1;   ///< index into Scene::materials
    std::string role;    ///< "media" | "abrasive"
};

/// Contact parameters of one unordered pair: two species, or a species and the wall.
struct InteractionSpec {
    int first = -1;              ///< species index
    int second = -1;             ///< species index, or kWallSpecies (−1) for the drum wall
    double restitution = 0;      ///< −, in (0, 1]
    double static_friction = 0;  ///< −, >= 0
    double rolling_friction = 0; ///< −, >= 0
};

struct DrumSpec {
    double diameter = 0;  ///< m, inner diameter D
    double length = 0;    ///< m, inner length L (end caps at z = 0 and z = L)
    double speed_rpm = 0; ///< rev/min, about +z; 0 = at rest
    int material = -1;    ///< index into Scene::materials
    double spin_up =
        0; ///< s, linear ramp of the speed from 0 at the start of rotation; 0 = at once
};

struct CompositionSpec {
    double fill_fraction = 0;         ///< bulk bed volume / drum volume, in (0, 0.6]
    double packing_fraction = 0.60;   ///< solid fraction of the bulk bed, in (0.3, 0.74]
    std::vector<double> volume_share; ///< per species, normalised to sum 1
};

struct ExplicitParticle {
    int species = -1;
    Vec3d position{};         ///< m
    Vec3d velocity{};         ///< m/s
    Vec3d angular_velocity{}; ///< rad/s
};

enum class RollingModel : std::uint8_t { none, rvd, constant_torque, ai_type_a };

struct ContactSpec {
    RollingModel rolling = RollingModel::rvd;
    bool clamp_tension = false; ///< clamp F_n >= 0 (docs/PHYSICS.md §8.5); default: tension allowed
};

/// How a run on MPI ranks cuts the drum into axial slabs at each neighbour rebuild (docs/MPI.md):
/// at the particle-count quantiles of z, or at the quantiles of a work weight by particle
/// (slab_cut.hpp). A single-process run ignores it.
enum class SlabBalance : std::uint8_t { count, work };

struct DecompositionSpec {
    SlabBalance balance = SlabBalance::work; ///< the default of scene files too
    /// With the work balance: the faces of the last rebuild are kept while the largest slab's
    /// work weight stays within this fraction above the mean (0: cut anew at every rebuild).
    double tolerance = 0.02;
};

struct TimeSpec {
    double duration = 0;         ///< s of simulated rotation (after settling)
    double step_fraction = 0.25; ///< Δt as a fraction of the Rayleigh time, in (0, 1]
    std::optional<double> step;  ///< s, explicit Δt (overrides step_fraction)
    double settle_time = 0.5;    ///< s, maximum settling time before rotation starts
};

struct StiffnessSpec {
    /// Shear modulus actually used for `material` (Pa); every material's G is multiplied by the
    /// same factor scale = shear_modulus / G_true(material). Empty = true stiffness (scale 1).
    std::optional<double> shear_modulus;
    int material = -1; ///< reference material index (default: the first species' material)
};

struct OutputSpec {
    double frame_interval = 0.05;   ///< s between frames and ledger rows
    double segment_interval = 0.01; ///< s, long contacts emit a segment event this often
    bool event_ids = false;         ///< store /events/ids
    /// s of simulated time between checkpoints in the run file (docs/HDF5_LAYOUT.md
    /// "Checkpoints"), taken at the first frame at or after each multiple, and one at a clean
    /// stop; 0 = none at all (no /checkpoint group).
    double checkpoint_interval = 1.0;
    /// s of simulated time between the checkpoints kept for good (the first checkpoint at or
    /// after each multiple is also copied to /checkpoint/kept, so that a branch may start at
    /// any of them); 0 = only the latest two.
    double checkpoint_keep_interval = 5.0;
    /// Filters of the run file's event columns and frames (compression.hpp).
    Compression compression = kDefaultCompression;
};

struct Scene {
    std::string name;
    std::string description;
    std::uint64_t seed = 1;
    Vec3d gravity{0.0, -9.81, 0.0};
    DrumSpec drum;
    std::vector<MaterialSpec> materials;
    std::vector<SpeciesSpec> species;
    std::vector<InteractionSpec> interactions; ///< every pair present exactly once
    CompositionSpec composition;               ///< used when `particles` is empty
    std::vector<ExplicitParticle> particles;   ///< explicit placement; replaces the fill
    ContactSpec contact;
    TimeSpec time;
    StiffnessSpec stiffness;
    OutputSpec output;
    DecompositionSpec decomposition;
    nlohmann::json source; ///< the JSON as loaded (after overrides), stored in /meta/scene
    /// The scene file's text byte for byte (before overrides), stored in /meta/scene_source;
    /// empty when the scene did not come from a file (SceneLoader::parse).
    std::string source_text;

    /// Factor applied to every shear modulus (1 when the scene runs at true stiffness).
    [[nodiscard]] double stiffness_scale() const;
    /// Shear modulus used in the contact model for a material (true value × stiffness_scale()).
    [[nodiscard]] double used_shear_modulus(int material) const;
    /// The interaction of species a and b (b may be kWallSpecies); throws InternalError if absent.
    [[nodiscard]] const InteractionSpec& interaction(int a, int b) const;
    /// Drum angular speed, rad/s.
    [[nodiscard]] double drum_omega() const;
    [[nodiscard]] std::vector<std::string> species_names() const;
};

} // namespace drumbeat::schema
