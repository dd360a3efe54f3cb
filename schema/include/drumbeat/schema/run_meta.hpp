#pragma once
/// @file run_meta.hpp
/// Everything a reader needs to interpret a run, stored in `/meta` (and `/particles`) of a file
/// and sent in the `hello` message of a stream.
#include "drumbeat/schema/pair_table.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace drumbeat::schema {

/// One row of `/meta/species`.
struct SpeciesInfo {
    std::string name;     ///< e.g. "media"
    std::string role;     ///< "media" | "abrasive"
    std::string material; ///< material name from the scene
    double diameter = 0;  ///< m
    double density = 0;   ///< kg/m³
};

/// The static particle table (`/particles/*`): one entry per particle, in frame order.
struct ParticleTable {
    std::vector<std::uint8_t> species; ///< index into RunMeta::species
    std::vector<float> radius;         ///< m
    [[nodiscard]] std::size_t size() const noexcept { return species.size(); }
};

struct RunMeta {
    std::uint32_t schema_version = 0;
    std::string run_id;           ///< unique id of the run (hex), same in file and stream
    std::string scene_json;       ///< the scene exactly as run (after --set overrides)
    std::string scene_source;     ///< the scene file's text as given (before overrides), or ""
    std::string software_version; ///< drumbeat version that produced the run
    std::uint64_t seed = 0;
    double drum_diameter = 0;    ///< m
    double drum_length = 0;      ///< m
    double drum_speed = 0;       ///< rad/s
    double frame_interval = 0;   ///< s
    double segment_interval = 0; ///< s
    std::vector<SpeciesInfo> species;
    PairTable pairs;
    ParticleTable particles;
};

} // namespace drumbeat::schema
