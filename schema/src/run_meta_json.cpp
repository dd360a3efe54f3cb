#include "drumbeat/schema/run_meta_json.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_header.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <string>

namespace drumbeat::schema {

using nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& pointer, const std::string& what) {
    throw SchemaMismatch(fmt::format("run meta {}: {}", pointer.empty() ? "/" : pointer, what));
}

std::string excerpt(const json& value) {
    std::string text = value.dump();
    if (text.size() > 40) {
        text = text.substr(0, 37) + "...";
    }
    return text;
}

const json& member(const json& object, const std::string& pointer, const char* key) {
    if (!object.is_object()) {
        fail(pointer, fmt::format("expected an object, got {}", excerpt(object)));
    }
    const auto it = object.find(key);
    if (it == object.end()) {
        fail(pointer + "/" + key, "missing key");
    }
    return *it;
}

std::string get_string(const json& value, const std::string& pointer) {
    if (!value.is_string()) {
        fail(pointer, fmt::format("expected a string, got {}", excerpt(value)));
    }
    return value.get<std::string>();
}

/// A finite number; with `non_negative`, also >= 0.
double get_number(const json& value, const std::string& pointer, bool non_negative) {
    if (!value.is_number()) {
        fail(pointer, fmt::format("expected a number, got {}", excerpt(value)));
    }
    const double x = value.get<double>();
    if (!std::isfinite(x) || (non_negative && x < 0)) {
        fail(pointer, fmt::format("{} is out of range: a finite number{} is allowed", x,
                                  non_negative ? " >= 0" : ""));
    }
    return x;
}

std::uint64_t get_unsigned(const json& value, const std::string& pointer, std::uint64_t max) {
    if (!value.is_number_integer() || (value.is_number_integer() && !value.is_number_unsigned() &&
                                       value.get<std::int64_t>() < 0)) {
        fail(pointer, fmt::format("expected an integer >= 0, got {}", excerpt(value)));
    }
    const auto x = value.get<std::uint64_t>();
    if (x > max) {
        fail(pointer, fmt::format("{} is out of range: at most {} is allowed", x, max));
    }
    return x;
}

int get_int(const json& value, const std::string& pointer, int lo, int hi) {
    if (!value.is_number_integer()) {
        fail(pointer, fmt::format("expected an integer, got {}", excerpt(value)));
    }
    const auto x = value.get<std::int64_t>();
    if (x < lo || x >= hi) {
        fail(pointer, fmt::format("{} is out of range: [{}, {}) is allowed", x, lo, hi));
    }
    return static_cast<int>(x);
}

const json& get_array(const json& value, const std::string& pointer) {
    if (!value.is_array()) {
        fail(pointer, fmt::format("expected an array, got {}", excerpt(value)));
    }
    return value;
}

std::vector<SpeciesInfo> read_species(const json& root) {
    const std::string base = "/species";
    const json& list = get_array(member(root, "", "species"), base);
    if (list.size() > 256) {
        fail(base, fmt::format("{} species: at most 256 are allowed (the species index is a u8)",
                               list.size()));
    }
    std::vector<SpeciesInfo> out;
    out.reserve(list.size());
    for (std::size_t k = 0; k < list.size(); ++k) {
        const std::string p = fmt::format("{}/{}", base, k);
        SpeciesInfo s;
        s.name = get_string(member(list[k], p, "name"), p + "/name");
        if (s.name.empty()) {
            fail(p + "/name", "empty name: a species needs a name");
        }
        s.role = get_string(member(list[k], p, "role"), p + "/role");
        if (s.role != "media" && s.role != "abrasive") {
            fail(p + "/role",
                 fmt::format("'{}' is not a role: \"media\" or \"abrasive\" is allowed", s.role));
        }
        s.material = get_string(member(list[k], p, "material"), p + "/material");
        s.diameter = get_number(member(list[k], p, "diameter"), p + "/diameter", true);
        s.density = get_number(member(list[k], p, "density"), p + "/density", true);
        out.push_back(std::move(s));
    }
    return out;
}

PairTable read_pairs(const json& root, int species) {
    const std::string base = "/pairs";
    const json& list = get_array(member(root, "", "pairs"), base);
    if (list.size() > 256) {
        fail(base, fmt::format("{} pairs: at most 256 are allowed (the pair index is a u8)",
                               list.size()));
    }
    std::vector<PairEntry> entries;
    entries.reserve(list.size());
    for (std::size_t k = 0; k < list.size(); ++k) {
        const std::string p = fmt::format("{}/{}", base, k);
        PairEntry e;
        e.name = get_string(member(list[k], p, "name"), p + "/name");
        e.first = get_int(member(list[k], p, "first"), p + "/first", 0, species);
        e.second = get_int(member(list[k], p, "second"), p + "/second", kWallSpecies, species);
        entries.push_back(std::move(e));
    }
    try {
        return PairTable::from_names(std::move(entries));
    } catch (const SchemaMismatch& e) {
        fail(base, e.what());
    }
}

ParticleTable read_particles(const json& root, std::size_t species) {
    const std::string base = "/particles";
    const json& object = member(root, "", "particles");
    const json& sp = get_array(member(object, base, "species"), base + "/species");
    const json& radius = get_array(member(object, base, "radius"), base + "/radius");
    if (sp.size() != radius.size()) {
        fail(base, fmt::format("{} species entries but {} radii: one of each per particle",
                               sp.size(), radius.size()));
    }
    ParticleTable out;
    out.species.reserve(sp.size());
    out.radius.reserve(radius.size());
    const std::uint64_t max_species = species == 0 ? 0 : species - 1;
    for (std::size_t k = 0; k < sp.size(); ++k) {
        const std::string p = fmt::format("{}/species/{}", base, k);
        if (species == 0) {
            fail(p, "a particle refers to a species but the run has none");
        }
        out.species.push_back(static_cast<std::uint8_t>(get_unsigned(sp[k], p, max_species)));
        const double r = get_number(radius[k], fmt::format("{}/radius/{}", base, k), true);
        if (r > static_cast<double>(std::numeric_limits<float>::max())) {
            fail(fmt::format("{}/radius/{}", base, k), "radius does not fit a float32");
        }
        out.radius.push_back(static_cast<float>(r));
    }
    return out;
}

} // namespace

json species_to_json(const SpeciesInfo& s) {
    return {{"name", s.name},
            {"role", s.role},
            {"material", s.material},
            {"diameter", s.diameter},
            {"density", s.density}};
}

json run_meta_to_json(const RunMeta& meta) {
    json species = json::array();
    for (const SpeciesInfo& s : meta.species) {
        species.push_back(species_to_json(s));
    }
    json pairs = json::array();
    for (const PairEntry& e : meta.pairs.entries()) {
        pairs.push_back({{"name", e.name}, {"first", e.first}, {"second", e.second}});
    }
    json radius = json::array();
    for (const float r : meta.particles.radius) {
        radius.push_back(static_cast<double>(r));
    }
    return json{
        {"schema_version", meta.schema_version},
        {"run_id", meta.run_id},
        {"software_version", meta.software_version},
        {"seed", meta.seed},
        {"drum",
         {{"diameter", meta.drum_diameter},
          {"length", meta.drum_length},
          {"speed", meta.drum_speed}}},
        {"frame_interval", meta.frame_interval},
        {"segment_interval", meta.segment_interval},
        {"scene", meta.scene_json},
        {"scene_source", meta.scene_source},
        {"species", std::move(species)},
        {"pairs", std::move(pairs)},
        {"particles", {{"species", meta.particles.species}, {"radius", std::move(radius)}}}};
}

RunMeta run_meta_from_json(const json& root) {
    if (!root.is_object()) {
        fail("", fmt::format("expected an object, got {}", excerpt(root)));
    }
    RunMeta meta;
    const auto version = get_unsigned(member(root, "", "schema_version"), "/schema_version",
                                      std::numeric_limits<std::uint32_t>::max());
    if (version != kSchemaVersion) {
        fail("/schema_version",
             fmt::format("run meta schema version {}; this drumbeat speaks version {}", version,
                         kSchemaVersion));
    }
    meta.schema_version = static_cast<std::uint32_t>(version);
    meta.run_id = get_string(member(root, "", "run_id"), "/run_id");
    try {
        (void)RunId::from_hex(meta.run_id);
    } catch (const SchemaMismatch& e) {
        fail("/run_id", e.what());
    }
    meta.software_version = get_string(member(root, "", "software_version"), "/software_version");
    meta.seed =
        get_unsigned(member(root, "", "seed"), "/seed", std::numeric_limits<std::uint64_t>::max());
    const json& drum = member(root, "", "drum");
    meta.drum_diameter = get_number(member(drum, "/drum", "diameter"), "/drum/diameter", true);
    meta.drum_length = get_number(member(drum, "/drum", "length"), "/drum/length", true);
    meta.drum_speed = get_number(member(drum, "/drum", "speed"), "/drum/speed", false);
    meta.frame_interval = get_number(member(root, "", "frame_interval"), "/frame_interval", true);
    meta.segment_interval =
        get_number(member(root, "", "segment_interval"), "/segment_interval", true);
    meta.scene_json = get_string(member(root, "", "scene"), "/scene");
    if (root.contains("scene_source")) { // optional: senders of older builds leave it out
        meta.scene_source = get_string(root.at("scene_source"), "/scene_source");
    }
    meta.species = read_species(root);
    meta.pairs = read_pairs(root, static_cast<int>(meta.species.size()));
    meta.particles = read_particles(root, meta.species.size());
    return meta;
}

void to_json(json& out, const RunMeta& meta) {
    out = run_meta_to_json(meta);
}

void from_json(const json& in, RunMeta& meta) {
    meta = run_meta_from_json(in);
}

} // namespace drumbeat::schema
