#include "drumbeat/schema/scene_loader.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/json_reader.hpp"
#include "drumbeat/schema/json_text.hpp"
#include "drumbeat/schema/pair_table.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

namespace drumbeat::schema {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxSpecies = 21; // the pair index is a u8 (pair_table.hpp)

std::string stem_of(const std::string& source) {
    return std::filesystem::path(source).stem().string();
}

bool valid_species_name(const std::string& name) {
    return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
        return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
               c == '_';
    });
}

/// Index of `name` among `names`; fails at `pointer` listing the allowed names.
int lookup(const std::vector<std::string>& names, const json& v, const std::string& source,
           const std::string& pointer, std::string_view what) {
    if (!v.is_string()) {
        JsonReader::fail(source, pointer,
                         fmt::format("expected a {} name (string), got {} {}; allowed: {}", what,
                                     JsonReader::type_name(v), JsonReader::show(v),
                                     fmt::join(names, ", ")));
    }
    const auto name = v.get<std::string>();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
        const auto near = JsonReader::closest(name, names);
        JsonReader::fail(source, pointer,
                         fmt::format("unknown {} \"{}\"{}; allowed: {}", what, name,
                                     near ? fmt::format(" (did you mean \"{}\"?)", *near) : "",
                                     fmt::join(names, ", ")));
    }
    return static_cast<int>(it - names.begin());
}

std::vector<std::string> material_names(const Scene& s) {
    std::vector<std::string> names;
    for (const auto& m : s.materials) {
        names.push_back(m.name);
    }
    return names;
}

void read_materials(JsonReader& root, Scene& s) {
    JsonReader mats = root.object("materials");
    if (mats.value().empty()) {
        mats.fail(mats.pointer(), "no materials given; allowed: an object {name: {density, "
                                  "shear_modulus, poisson}} with at least one entry");
    }
    for (const auto& [name, body] : mats.value().items()) {
        JsonReader m(body, mats.child(name), root.source());
        MaterialSpec spec;
        spec.name = name;
        spec.density = m.number("density", Range::positive(), "kg/m^3");
        spec.shear_modulus = m.number("shear_modulus", Range::positive(), "Pa");
        spec.poisson = m.number("poisson", Range::open(-1.0, 0.5), "");
        m.finish();
        (void)mats.has(name);
        s.materials.push_back(spec);
    }
}

void read_drum(JsonReader& root, Scene& s) {
    JsonReader d = root.object("drum");
    s.drum.diameter = d.number("diameter", Range::positive(), "m");
    s.drum.length = d.number("length", Range::positive(), "m");
    s.drum.speed_rpm = d.number("speed_rpm", Range::non_negative(), "rev/min");
    s.drum.spin_up = d.number_or("spin_up", 0.0, Range::non_negative(), "s");
    s.drum.material = lookup(material_names(s), d.require("material", "a material name"),
                             root.source(), d.child("material"), "material");
    d.finish();
}

void read_species(JsonReader& root, Scene& s) {
    const json& arr = root.array("species", "an array of {name, diameter, material, role}");
    const std::string base = root.child("species");
    if (arr.empty() || arr.size() > kMaxSpecies) {
        root.fail(base, fmt::format("{} species given; allowed: 1 to {}", arr.size(), kMaxSpecies));
    }
    const double limit = std::min(s.drum.diameter, s.drum.length);
    for (std::size_t i = 0; i < arr.size(); ++i) {
        JsonReader r(arr[i], fmt::format("{}/{}", base, i), root.source());
        SpeciesSpec sp;
        sp.name = r.string("name");
        if (!valid_species_name(sp.name) || sp.name == "wall") {
            r.fail(r.child("name"),
                   fmt::format("species name \"{}\" is not allowed; allowed: letters, digits and "
                               "'_' only, unique, not the reserved name \"wall\"",
                               sp.name));
        }
        for (const auto& other : s.species) {
            if (other.name == sp.name) {
                r.fail(r.child("name"), fmt::format("duplicate species name \"{}\"; allowed: "
                                                    "unique names",
                                                    sp.name));
            }
        }
        sp.diameter = r.number("diameter", Range::positive(), "m");
        if (sp.diameter >= limit) {
            r.fail(r.child("diameter"),
                   fmt::format("species \"{}\" (diameter {} m) does not fit in the drum; allowed: "
                               "< min(drum diameter, drum length) = {} m",
                               sp.name, sp.diameter, limit));
        }
        sp.material = lookup(material_names(s), r.require("material", "a material name"),
                             root.source(), r.child("material"), "material");
        sp.role = r.string("role");
        if (sp.role != "media" && sp.role != "abrasive") {
            r.fail(r.child("role"),
                   fmt::format("role \"{}\" is not known; allowed: media, abrasive", sp.role));
        }
        r.finish();
        s.species.push_back(sp);
    }
}

void read_interactions(JsonReader& root, Scene& s) {
    const json& arr =
        root.array("interactions", "an array of {pair, restitution, static_friction, "
                                   "rolling_friction}, one per species pair and species-wall pair");
    const std::string base = root.child("interactions");
    auto names = s.species_names();
    names.push_back("wall");
    const int n = static_cast<int>(s.species.size());
    std::map<std::pair<int, int>, std::size_t> seen;
    for (std::size_t i = 0; i < arr.size(); ++i) {
        JsonReader r(arr[i], fmt::format("{}/{}", base, i), root.source());
        const json& pair = r.require("pair", "[species, species or \"wall\"]");
        const std::string pp = r.child("pair");
        if (!pair.is_array() || pair.size() != 2) {
            r.fail(pp, fmt::format("expected [name, name], got {}; allowed: two of {}",
                                   JsonReader::show(pair), fmt::join(names, ", ")));
        }
        int a = lookup(names, pair[0], root.source(), pp + "/0", "species");
        int b = lookup(names, pair[1], root.source(), pp + "/1", "species");
        a = a == n ? kWallSpecies : a;
        b = b == n ? kWallSpecies : b;
        if (a == kWallSpecies && b == kWallSpecies) {
            r.fail(pp, "pair [\"wall\", \"wall\"] is meaningless; allowed: at least one species");
        }
        if (a == kWallSpecies || (b != kWallSpecies && b < a)) {
            std::swap(a, b);
        }
        if (const auto it = seen.find({a, b}); it != seen.end()) {
            r.fail(pp, fmt::format("duplicate interaction for pair {}; it is already given at "
                                   "{}/{}; allowed: exactly one interaction per pair",
                                   JsonReader::show(pair), base, it->second));
        }
        seen[{a, b}] = i;
        InteractionSpec it;
        it.first = a;
        it.second = b;
        it.restitution = r.number("restitution", Range::open_closed(0.0, 1.0), "");
        it.static_friction = r.number("static_friction", Range::non_negative(), "");
        it.rolling_friction = r.number("rolling_friction", Range::non_negative(), "");
        r.finish();
        s.interactions.push_back(it);
    }
    const PairTable table(s.species_names());
    for (const auto& e : table.entries()) {
        const int a = e.second == kWallSpecies ? e.first : std::min(e.first, e.second);
        const int b = e.second == kWallSpecies ? kWallSpecies : std::max(e.first, e.second);
        if (!seen.contains({a, b})) {
            root.fail(base, fmt::format("no interaction for pair {}; allowed: exactly one "
                                        "interaction for every species pair and species-wall pair",
                                        e.name));
        }
    }
}

void read_composition(JsonReader& root, Scene& s) {
    JsonReader c = root.object("composition");
    s.composition.fill_fraction = c.number("fill_fraction", Range::open_closed(0.0, 0.6), "");
    s.composition.packing_fraction =
        c.number_or("packing_fraction", 0.60, Range::open_closed(0.3, 0.74), "");
    s.composition.volume_share.assign(s.species.size(), 1.0);
    if (auto vr = c.optional_object("volume_ratio")) {
        const auto names = s.species_names();
        std::vector<bool> given(names.size(), false);
        for (const auto& [name, v] : vr->value().items()) {
            const int k = lookup(names, json(name), root.source(), vr->child(name), "species");
            s.composition.volume_share[static_cast<std::size_t>(k)] =
                JsonReader::as_number(v, root.source(), vr->child(name), Range::non_negative(), "");
            given[static_cast<std::size_t>(k)] = true;
        }
        for (std::size_t k = 0; k < names.size(); ++k) {
            if (!given[k]) {
                vr->fail(vr->pointer(), fmt::format("no share for species \"{}\"; allowed: a "
                                                    "share >= 0 for every species",
                                                    names[k]));
            }
        }
    }
    double sum = 0;
    for (const double v : s.composition.volume_share) {
        sum += v;
    }
    if (!(sum > 0)) {
        c.fail(c.child("volume_ratio"), "all shares are 0; allowed: shares >= 0 with a sum > 0");
    }
    for (double& v : s.composition.volume_share) {
        v /= sum;
    }
    c.finish();

    // The bed at the stated packing must fit in the volume the particle centres and bodies can
    // reach: a cylinder shrunk by the largest radius at the shell and at both end caps.
    double r_max = 0;
    for (std::size_t k = 0; k < s.species.size(); ++k) {
        if (s.composition.volume_share[k] > 0) {
            r_max = std::max(r_max, 0.5 * s.species[k].diameter);
        }
    }
    const double big_r = 0.5 * s.drum.diameter;
    const double v_drum = std::numbers::pi * big_r * big_r * s.drum.length;
    const double v_usable =
        std::numbers::pi * (big_r - r_max) * (big_r - r_max) * (s.drum.length - 2 * r_max);
    const double v_bed = s.composition.fill_fraction * v_drum;
    if (v_bed > v_usable) {
        c.fail(c.child("fill_fraction"),
               fmt::format("fill {} cannot fit: bed volume {:.4g} m^3 exceeds the {:.4g} m^3 the "
                           "particles can occupy (drum shrunk by the largest radius {} m); "
                           "allowed: fill_fraction <= {:.4g} for this drum",
                           s.composition.fill_fraction, v_bed, v_usable, r_max, v_usable / v_drum));
    }
}

void read_particles(JsonReader& root, Scene& s) {
    const json& arr =
        root.array("particles", "an array of {species, position, velocity, angular_velocity}");
    const std::string base = root.child("particles");
    if (arr.empty()) {
        root.fail(base, "the particle list is empty; allowed: at least one particle (or use "
                        "\"composition\" for a random fill)");
    }
    const auto names = s.species_names();
    const double big_r = 0.5 * s.drum.diameter;
    for (std::size_t i = 0; i < arr.size(); ++i) {
        JsonReader r(arr[i], fmt::format("{}/{}", base, i), root.source());
        ExplicitParticle p;
        p.species = lookup(names, r.require("species", "a species name"), root.source(),
                           r.child("species"), "species");
        p.position = JsonReader::as_vec3(r.require("position", "[x, y, z] in m"), root.source(),
                                         r.child("position"), "m");
        p.velocity = r.vec3_or("velocity", {0, 0, 0}, "m/s");
        p.angular_velocity = r.vec3_or("angular_velocity", {0, 0, 0}, "rad/s");
        r.finish();
        const double rad = 0.5 * s.species[static_cast<std::size_t>(p.species)].diameter;
        const auto& x = p.position;
        const double rho = std::hypot(x[0], x[1]);
        const double slack = 1e-12 * s.drum.diameter;
        if (rho + rad > big_r + slack || x[2] < rad - slack || x[2] > s.drum.length - rad + slack) {
            r.fail(r.child("position"),
                   fmt::format("particle {} at [{}, {}, {}] (radius {} m) is outside the drum; "
                               "allowed: sqrt(x^2+y^2) <= {} m and {} <= z <= {} m",
                               i, x[0], x[1], x[2], rad, big_r - rad, rad, s.drum.length - rad));
        }
        s.particles.push_back(p);
    }
    // Overlaps: sweep along x (touching is allowed, any overlap is not).
    std::vector<std::size_t> order(s.particles.size());
    double r_max = 0;
    for (std::size_t i = 0; i < order.size(); ++i) {
        order[i] = i;
        r_max =
            std::max(r_max, s.species[static_cast<std::size_t>(s.particles[i].species)].diameter);
    }
    const auto xs = [&](std::size_t i) { return s.particles[i].position[0]; };
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return xs(a) < xs(b); });
    for (std::size_t u = 0; u < order.size(); ++u) {
        for (std::size_t w = u + 1; w < order.size() && xs(order[w]) - xs(order[u]) < r_max; ++w) {
            const auto& p = s.particles[order[u]];
            const auto& q = s.particles[order[w]];
            const double reach = 0.5 * (s.species[static_cast<std::size_t>(p.species)].diameter +
                                        s.species[static_cast<std::size_t>(q.species)].diameter);
            const double d =
                std::hypot(p.position[0] - q.position[0], p.position[1] - q.position[1],
                           p.position[2] - q.position[2]);
            if (d < reach * (1 - 1e-12)) {
                const std::size_t lo = std::min(order[u], order[w]);
                const std::size_t hi = std::max(order[u], order[w]);
                root.fail(fmt::format("{}/{}/position", base, hi),
                          fmt::format("particle {} overlaps particle {}: centre distance {} m < "
                                      "sum of radii {} m; allowed: distance >= sum of radii",
                                      hi, lo, d, reach));
            }
        }
    }
}

void read_contact_time_output(JsonReader& root, Scene& s) {
    if (auto c = root.optional_object("contact")) {
        const std::string model = c->string_or("rolling_model", "rvd");
        static const std::vector<std::string> models = {"none", "rvd", "constant_torque",
                                                        "ai_type_a"};
        const int k =
            lookup(models, json(model), root.source(), c->child("rolling_model"), "rolling model");
        s.contact.rolling = static_cast<RollingModel>(k);
        s.contact.clamp_tension = c->boolean_or("clamp_tension", false);
        c->finish();
    }
    JsonReader t = root.object("time");
    s.time.duration = t.number("duration", Range::non_negative(), "s");
    s.time.step_fraction = t.number_or("step_fraction", 0.25, Range::open_closed(0.0, 1.0), "");
    s.time.step = t.optional_number("step", Range::positive(), "s");
    s.time.settle_time = t.number_or("settle_time", 0.5, Range::non_negative(), "s");
    t.finish();
    if (auto st = root.optional_object("stiffness")) {
        s.stiffness.shear_modulus = st->optional_number("shear_modulus", Range::positive(), "Pa");
        s.stiffness.material = st->has("material")
                                   ? lookup(material_names(s), st->value().at("material"),
                                            root.source(), st->child("material"), "material")
                                   : s.species.front().material;
        st->finish();
    } else {
        s.stiffness.material = s.species.front().material;
    }
    if (auto o = root.optional_object("output")) {
        s.output.frame_interval = o->number_or("frame_interval", 0.05, Range::positive(), "s");
        s.output.segment_interval = o->number_or("segment_interval", 0.01, Range::positive(), "s");
        s.output.event_ids = o->boolean_or("event_ids", false);
        s.output.checkpoint_interval = o->number_or(
            "checkpoint_interval", OutputSpec{}.checkpoint_interval, Range::non_negative(), "s");
        s.output.checkpoint_keep_interval =
            o->number_or("checkpoint_keep_interval", OutputSpec{}.checkpoint_keep_interval,
                         Range::non_negative(), "s");
        const std::string compression =
            o->string_or("compression", std::string(compression_name(kDefaultCompression)));
        if (const std::string problem = compression_problem(compression); !problem.empty()) {
            root.fail(o->child("compression"), problem);
        }
        s.output.compression = *parse_compression(compression);
        o->finish();
    }
}

// The default is the work balance (docs/SCENE_FORMAT.md "decomposition"), DecompositionSpec's.
void read_decomposition(JsonReader& root, Scene& s) {
    if (auto d = root.optional_object("decomposition")) {
        const std::string balance = d->string_or("balance", "work");
        static const std::vector<std::string> balances = {"count", "work"};
        s.decomposition.balance = static_cast<SlabBalance>(
            lookup(balances, json(balance), root.source(), d->child("balance"), "slab balance"));
        s.decomposition.tolerance =
            d->number_or("tolerance", DecompositionSpec{}.tolerance, Range::closed(0.0, 1.0), "");
        d->finish();
    }
}

} // namespace

json SceneLoader::parse_text(std::string_view text, const std::string& source_name) {
    JsonTextOptions options;
    options.allowed = "a JSON object as described in docs/SCENE_FORMAT.md";
    return parse_json_text(text, source_name, options);
}

Scene SceneLoader::load_file(const std::filesystem::path& path,
                             const std::vector<std::string>& overrides) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw IoError(fmt::format("{}: cannot open the scene file for reading", path.string()));
    }
    std::ostringstream buf;
    buf << in.rdbuf();
    const std::string source = path.string();
    std::string text = buf.str();
    json doc = parse_text(text, source);
    for (const auto& o : overrides) {
        apply_assignment(doc, o);
    }
    Scene s = parse(doc, source);
    s.source_text = std::move(text);
    return s;
}

Scene SceneLoader::parse(const json& doc, const std::string& source_name) {
    JsonReader root(doc, "", source_name);
    const json& version = root.require("schema_version", "1");
    if (!version.is_number_integer() || version.get<std::int64_t>() != kSchemaVersion) {
        root.fail("/schema_version",
                  fmt::format("schema_version {} is not supported by this build; allowed: {}",
                              JsonReader::show(version), kSchemaVersion));
    }
    Scene s;
    s.name = root.string_or("name", stem_of(source_name));
    s.description = root.string_or("description", "");
    s.seed = root.unsigned_or("seed", 1);
    s.gravity = root.vec3_or("gravity", {0.0, -9.81, 0.0}, "m/s^2");
    read_materials(root, s);
    read_drum(root, s);
    read_species(root, s);
    read_interactions(root, s);
    const bool has_comp = root.has("composition");
    const bool has_list = root.has("particles");
    if (has_comp && has_list) {
        root.fail("/particles", "both \"composition\" and \"particles\" are given; allowed: one "
                                "of them (random fill or explicit placement)");
    }
    if (has_list) {
        read_particles(root, s);
    } else if (has_comp) {
        read_composition(root, s);
    } else {
        root.fail("/composition", "required key \"composition\" is missing; allowed: "
                                  "\"composition\" (random fill) or \"particles\" (explicit list)");
    }
    read_contact_time_output(root, s);
    read_decomposition(root, s);
    root.finish();
    s.source = doc;
    return s;
}

} // namespace drumbeat::schema
