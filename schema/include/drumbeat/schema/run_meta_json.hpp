#pragma once
/// @file run_meta_json.hpp
/// RunMeta <-> JSON, as sent in the `hello` message (and usable for /meta). Layout:
///
///   { "schema_version": 1, "run_id": "<32 hex>", "software_version": "0.1.0", "seed": 1,
///     "drum": {"diameter": m, "length": m, "speed": rad/s},
///     "frame_interval": s, "segment_interval": s,
///     "scene": "<the scene JSON as run, as one string>",
///     "species": [{"name", "role", "material", "diameter": m, "density": kg/m³}, ...],
///     "pairs": [{"name": "abrasive-media", "first": 0, "second": 1}, ...]   (second −1 = wall)
///     "particles": {"species": [u8, ...], "radius": [m, ...]} }
///
/// Doubles are written with 17 significant digits and floats widened to double, so a round trip
/// is exact. Unknown keys are ignored (additions do not change the schema version).
#include "drumbeat/schema/run_meta.hpp"

#include <nlohmann/json.hpp>

namespace drumbeat::schema {

[[nodiscard]] nlohmann::json run_meta_to_json(const RunMeta& meta);

/// One species row as JSON: {"name", "role", "material", "diameter", "density"} (m, kg/m³).
[[nodiscard]] nlohmann::json species_to_json(const SpeciesInfo& species);

/// Validates and converts. Throws SchemaMismatch naming the field by JSON pointer ("run meta
/// /species/1/diameter: ...") when a key is missing, of the wrong type or out of range, and when
/// schema_version is not kSchemaVersion. Allowed: run_id 32 hex digits; drum sizes, intervals,
/// species diameter and density, radii finite and >= 0; drum speed finite; role "media" or
/// "abrasive"; at most 256 pairs with first in [0, species), second in [−1, species), unique
/// names; particle species < species count and one radius per particle.
[[nodiscard]] RunMeta run_meta_from_json(const nlohmann::json& json);

/// nlohmann ADL hooks: `nlohmann::json j = meta;` and `j.get<RunMeta>()`.
void to_json(nlohmann::json& json, const RunMeta& meta);
void from_json(const nlohmann::json& json, RunMeta& meta);

} // namespace drumbeat::schema
