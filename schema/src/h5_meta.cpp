#include "h5_meta.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/version.hpp"
#include "h5_io.hpp"
#include "h5_layout.hpp"

#include <fmt/format.h>

namespace drumbeat::schema {

namespace L = h5_layout;

/// /meta/scene_source: the scene file's text as given (docs/HDF5_LAYOUT.md).
constexpr const char* kSceneSource = "scene_source";

namespace {

std::string in(const std::string& path, const char* object) {
    return fmt::format("file {}, {}", path, object);
}

} // namespace

void h5_write_meta(hid_t file, const RunMeta& meta, const std::string& path) {
    if (meta.particles.species.size() != meta.particles.radius.size()) {
        throw SchemaMismatch(
            fmt::format("run {}: particle table has {} species entries but {} radii", path,
                        meta.particles.species.size(), meta.particles.radius.size()));
    }
    const std::string w = in(path, L::kMeta);
    const H5Handle group =
        H5Handle::group(H5Gcreate2(file, L::kMeta, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), w);
    const hid_t g = group.get();
    h5_write_attribute<std::uint32_t>(g, L::kSchemaVersion, kSchemaVersion, w);
    h5_write_string_attribute(g, L::kRunId, meta.run_id, w);
    h5_write_string_attribute(
        g, L::kSoftwareVersion,
        meta.software_version.empty() ? std::string(kSoftwareVersion) : meta.software_version, w);
    h5_write_attribute<std::uint64_t>(g, L::kSeed, meta.seed, w);
    h5_write_attribute<double>(g, L::kDrumDiameter, meta.drum_diameter, w);
    h5_write_attribute<double>(g, L::kDrumLength, meta.drum_length, w);
    h5_write_attribute<double>(g, L::kDrumSpeed, meta.drum_speed, w);
    h5_write_attribute<double>(g, L::kFrameInterval, meta.frame_interval, w);
    h5_write_attribute<double>(g, L::kSegmentInterval, meta.segment_interval, w);
    h5_write_attribute<std::uint8_t>(g, L::kComplete, 0, w);
    h5_write_string(g, L::kScene, meta.scene_json, w);
    h5_write_string(g, kSceneSource, meta.scene_source, w);

    // Pair table: names as a string dataset, species indices as attributes of it.
    std::vector<std::string> names;
    std::vector<std::int32_t> first;
    std::vector<std::int32_t> second;
    for (const PairEntry& e : meta.pairs.entries()) {
        names.push_back(e.name);
        first.push_back(e.first);
        second.push_back(e.second);
    }
    h5_write_strings(g, L::kPairs, names, w);
    {
        const std::string pw = in(path, "/meta/pairs");
        const H5Handle pairs = H5Handle::dataset(H5Dopen2(g, L::kPairs, H5P_DEFAULT), pw);
        h5_write_array_attribute(pairs.get(), L::kPairFirst, first, pw);
        h5_write_array_attribute(pairs.get(), L::kPairSecond, second, pw);
    }

    // Species table: one column per field under /meta/species.
    const std::string sw = in(path, "/meta/species");
    const H5Handle species =
        H5Handle::group(H5Gcreate2(g, L::kSpecies, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), sw);
    std::vector<std::string> s_name, s_role, s_material;
    std::vector<double> s_diameter, s_density;
    for (const SpeciesInfo& s : meta.species) {
        s_name.push_back(s.name);
        s_role.push_back(s.role);
        s_material.push_back(s.material);
        s_diameter.push_back(s.diameter);
        s_density.push_back(s.density);
    }
    h5_write_strings(species.get(), L::kSpeciesName, s_name, sw);
    h5_write_strings(species.get(), L::kSpeciesRole, s_role, sw);
    h5_write_strings(species.get(), L::kSpeciesMaterial, s_material, sw);
    h5_write_vector(species.get(), L::kSpeciesDiameter, s_diameter, sw);
    h5_write_vector(species.get(), L::kSpeciesDensity, s_density, sw);

    const std::string pw = in(path, L::kParticles);
    const H5Handle particles =
        H5Handle::group(H5Gcreate2(file, L::kParticles, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), pw);
    h5_write_vector(particles.get(), L::kParticleSpecies, meta.particles.species, pw);
    h5_write_vector(particles.get(), L::kParticleRadius, meta.particles.radius, pw);
}

RunMeta h5_read_meta(hid_t file, const std::string& path) {
    const std::string w = in(path, L::kMeta);
    if (!h5_has_link(file, L::kMeta, in(path, "/"))) {
        throw SchemaMismatch(fmt::format("file {} has no /meta group: not a drumbeat run file "
                                         "(this drumbeat reads schema version {})",
                                         path, kSchemaVersion));
    }
    const H5Handle group = H5Handle::group(H5Gopen2(file, L::kMeta, H5P_DEFAULT), w);
    const hid_t g = group.get();
    if (!h5_has_attribute(g, L::kSchemaVersion, w)) {
        throw SchemaMismatch(fmt::format("file {} has no schema version (attribute "
                                         "/meta/schema_version); this drumbeat reads version {}",
                                         path, kSchemaVersion));
    }
    RunMeta meta;
    meta.schema_version = h5_read_attribute<std::uint32_t>(g, L::kSchemaVersion, w);
    if (meta.schema_version != kSchemaVersion) {
        throw SchemaMismatch(fmt::format("file {} has schema version {}; this drumbeat reads "
                                         "version {}",
                                         path, meta.schema_version, kSchemaVersion));
    }
    meta.run_id = h5_read_string_attribute(g, L::kRunId, w);
    meta.software_version = h5_read_string_attribute(g, L::kSoftwareVersion, w);
    meta.seed = h5_read_attribute<std::uint64_t>(g, L::kSeed, w);
    meta.drum_diameter = h5_read_attribute<double>(g, L::kDrumDiameter, w);
    meta.drum_length = h5_read_attribute<double>(g, L::kDrumLength, w);
    meta.drum_speed = h5_read_attribute<double>(g, L::kDrumSpeed, w);
    meta.frame_interval = h5_read_attribute<double>(g, L::kFrameInterval, w);
    meta.segment_interval = h5_read_attribute<double>(g, L::kSegmentInterval, w);
    meta.scene_json = h5_read_string(g, L::kScene, w);
    if (h5_has_link(g, kSceneSource, w)) { // absent in files written before it was added
        meta.scene_source = h5_read_string(g, kSceneSource, w);
    }

    const std::vector<std::string> names = h5_read_strings(g, L::kPairs, w);
    std::vector<std::int32_t> first;
    std::vector<std::int32_t> second;
    {
        const std::string pw = in(path, "/meta/pairs");
        const H5Handle pairs = H5Handle::dataset(H5Dopen2(g, L::kPairs, H5P_DEFAULT), pw);
        first = h5_read_array_attribute<std::int32_t>(pairs.get(), L::kPairFirst, pw);
        second = h5_read_array_attribute<std::int32_t>(pairs.get(), L::kPairSecond, pw);
    }
    if (first.size() != names.size() || second.size() != names.size()) {
        throw SchemaMismatch(fmt::format("file {}: /meta/pairs has {} names but {} / {} species "
                                         "indices",
                                         path, names.size(), first.size(), second.size()));
    }
    std::vector<PairEntry> entries;
    for (std::size_t k = 0; k < names.size(); ++k) {
        entries.push_back({names[k], first[k], second[k]});
    }
    meta.pairs = PairTable::from_names(std::move(entries));

    const std::string sw = in(path, "/meta/species");
    const H5Handle species = H5Handle::group(H5Gopen2(g, L::kSpecies, H5P_DEFAULT), sw);
    const auto s_name = h5_read_strings(species.get(), L::kSpeciesName, sw);
    const auto s_role = h5_read_strings(species.get(), L::kSpeciesRole, sw);
    const auto s_material = h5_read_strings(species.get(), L::kSpeciesMaterial, sw);
    const auto s_diameter = h5_read_vector<double>(species.get(), L::kSpeciesDiameter, sw);
    const auto s_density = h5_read_vector<double>(species.get(), L::kSpeciesDensity, sw);
    const std::size_t n = s_name.size();
    if (s_role.size() != n || s_material.size() != n || s_diameter.size() != n ||
        s_density.size() != n) {
        throw SchemaMismatch(
            fmt::format("file {}: the columns of /meta/species differ in length", path));
    }
    for (std::size_t k = 0; k < n; ++k) {
        meta.species.push_back({s_name[k], s_role[k], s_material[k], s_diameter[k], s_density[k]});
    }

    const std::string pw = in(path, L::kParticles);
    const H5Handle particles = H5Handle::group(H5Gopen2(file, L::kParticles, H5P_DEFAULT), pw);
    meta.particles.species = h5_read_vector<std::uint8_t>(particles.get(), L::kParticleSpecies, pw);
    meta.particles.radius = h5_read_vector<float>(particles.get(), L::kParticleRadius, pw);
    if (meta.particles.species.size() != meta.particles.radius.size()) {
        throw SchemaMismatch(fmt::format("file {}: /particles/species has {} entries but "
                                         "/particles/radius {}",
                                         path, meta.particles.species.size(),
                                         meta.particles.radius.size()));
    }
    return meta;
}

} // namespace drumbeat::schema
