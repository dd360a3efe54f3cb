#include "import_run.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/schema/version.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <sstream>

namespace drumbeat::analyzer::app {

namespace {

std::vector<std::string> split_colon(const std::string& s) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(s);
    while (std::getline(in, part, ':')) {
        parts.push_back(part);
    }
    return parts;
}

double positive(const std::string& text, const char* option, const std::string& whole,
                const char* what) {
    double v = 0.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() ||
        !std::isfinite(v) || v < 0.0 || (v == 0.0 && std::string_view(what) != "rpm")) {
        throw ConfigError(option, fmt::format("bad {} '{}' in '{}'; allowed: a finite number > 0",
                                              what, text, whole));
    }
    return v;
}

int species_index(const schema::RunMeta& meta, const std::string& name) {
    for (std::size_t k = 0; k < meta.species.size(); ++k) {
        if (meta.species[k].name == name) {
            return static_cast<int>(k);
        }
    }
    return -2;
}

std::string species_list(const schema::RunMeta& meta, bool wall) {
    std::string s;
    for (const auto& sp : meta.species) {
        s += (s.empty() ? "" : ", ") + sp.name;
    }
    return wall ? s + ", wall" : s;
}

} // namespace

schema::RunMeta import_meta(const ImportArgs& a) {
    schema::RunMeta m;
    m.schema_version = schema::kSchemaVersion;
    m.software_version = schema::kSoftwareVersion;
    if (!a.scene.empty()) {
        if (!a.drum.empty() || !a.species.empty()) {
            throw ConfigError("--scene", "give --scene or --drum with --species, not both");
        }
        const auto scene = schema::SceneLoader::load_file(a.scene);
        m.seed = scene.seed;
        m.scene_json = scene.source.dump();
        m.scene_source = scene.source_text;
        m.drum_diameter = scene.drum.diameter;
        m.drum_length = scene.drum.length;
        m.drum_speed = scene.drum_omega();
        m.frame_interval = scene.output.frame_interval;
        m.segment_interval = scene.output.segment_interval;
        for (const auto& s : scene.species) {
            const auto& mat = scene.materials.at(static_cast<std::size_t>(s.material));
            m.species.push_back({s.name, s.role, mat.name, s.diameter, mat.density});
        }
    } else {
        if (a.drum.empty() || a.species.empty()) {
            throw ConfigError("--scene", "give --scene SCENE.json, or --drum D:L:RPM with "
                                         "--species NAME:ROLE:DIAMETER:DENSITY for each species");
        }
        const auto d = split_colon(a.drum);
        if (d.size() != 3) {
            throw ConfigError("--drum", fmt::format("bad drum '{}'; allowed: D:L:RPM (m, m, "
                                                    "rev/min), e.g. 0.1:0.04:60",
                                                    a.drum));
        }
        m.drum_diameter = positive(d[0], "--drum", a.drum, "diameter");
        m.drum_length = positive(d[1], "--drum", a.drum, "length");
        m.drum_speed = positive(d[2], "--drum", a.drum, "rpm") * 2.0 * std::numbers::pi / 60.0;
        nlohmann::json species = nlohmann::json::array();
        for (const auto& s : a.species) {
            const auto p = split_colon(s);
            if (p.size() != 4 || p[0].empty() || p[0] == "wall" ||
                p[0].find('-') != std::string::npos || (p[1] != "media" && p[1] != "abrasive")) {
                throw ConfigError("--species",
                                  fmt::format("bad species '{}'; allowed: NAME:ROLE:DIAMETER:"
                                              "DENSITY with ROLE media or abrasive (m, kg/m³), "
                                              "NAME without '-' and not 'wall'",
                                              s));
            }
            if (species_index(m, p[0]) >= 0) {
                throw ConfigError("--species", fmt::format("species '{}' given twice", p[0]));
            }
            m.species.push_back({p[0], p[1], "imported", positive(p[2], "--species", s, "diameter"),
                                 positive(p[3], "--species", s, "density")});
            species.push_back({{"name", p[0]},
                               {"role", p[1]},
                               {"diameter", m.species.back().diameter},
                               {"density", m.species.back().density}});
        }
        m.scene_json = nlohmann::json{
            {"name", std::filesystem::path(a.events).stem().string()},
            {"drum",
             {{"diameter", m.drum_diameter},
              {"length", m.drum_length},
              {"speed_rpm", std::stod(d[2])}}},
            {"species",
             species}}.dump();
    }
    if (m.species.empty() || m.species.size() > 21) {
        throw ConfigError("--species", fmt::format("{} species; allowed: 1..21", m.species.size()));
    }
    std::vector<std::string> names;
    for (const auto& s : m.species) {
        names.push_back(s.name);
    }
    m.pairs = schema::PairTable(names);
    return m;
}

std::vector<schema::CollisionEvent> import_events(const CsvTable& t, const schema::RunMeta& meta) {
    const auto time = t.require("time", "s");
    const auto x = t.require("x", "contact point, m");
    const auto y = t.require("y", "contact point, m");
    const auto z = t.require("z", "contact point, m");
    const auto pair = t.column("pair");
    std::optional<std::size_t> s1;
    std::optional<std::size_t> s2;
    if (!pair) {
        s1 = t.require("species1", "or a column 'pair'");
        s2 = t.require("species2", "or a column 'pair'");
    }
    const auto energy = t.column("energy");
    const auto normal = t.column("energy_normal");
    const auto tangential = t.column("energy_tangential");
    const auto rolling = t.column("energy_rolling");
    if (!energy && !normal && !tangential && !rolling) {
        (void)t.require("energy", "J dissipated, or energy_normal and energy_tangential");
    }
    const auto speed = t.column("impact_speed");
    const auto kind = t.column("kind");
    std::string pair_names;
    for (const auto& p : meta.pairs.entries()) {
        pair_names += (pair_names.empty() ? "" : ", ") + p.name;
    }
    std::vector<schema::CollisionEvent> events;
    events.reserve(t.rows().size());
    for (const auto& row : t.rows()) {
        schema::CollisionEvent e{};
        e.time = t.number(row, time, "a finite time in s");
        e.position[0] = static_cast<float>(t.number(row, x));
        e.position[1] = static_cast<float>(t.number(row, y));
        e.position[2] = static_cast<float>(t.number(row, z));
        if (pair) {
            const auto k = meta.pairs.find(row.cells[*pair]);
            if (!k) {
                t.fail(row, *pair, "a pair of the run: " + pair_names);
            }
            e.pair = *k;
        } else {
            const int a = row.cells[*s1] == "wall" ? schema::kWallSpecies
                                                   : species_index(meta, row.cells[*s1]);
            const int b = row.cells[*s2] == "wall" ? schema::kWallSpecies
                                                   : species_index(meta, row.cells[*s2]);
            if (a == -2) {
                t.fail(row, *s1, "a species of the run: " + species_list(meta, true));
            }
            if (b == -2 || (a == schema::kWallSpecies && b == schema::kWallSpecies)) {
                t.fail(row, *s2, "a species of the run: " + species_list(meta, a != -1));
            }
            e.pair = meta.pairs.index(a, b);
        }
        const auto part = [&](std::optional<std::size_t> c) {
            return c ? static_cast<float>(t.number(row, *c, "a finite energy in J")) : 0.0f;
        };
        if (normal || tangential || rolling) {
            e.energy_normal = part(normal);
            e.energy_tangential = part(tangential);
            e.energy_rolling = part(rolling);
            if (energy) {
                const double total = t.number(row, *energy, "a finite energy in J");
                const double sum = e.energy();
                if (std::fabs(total - sum) > 1e-6 * std::max(std::fabs(total), std::fabs(sum))) {
                    t.fail(row, *energy,
                           fmt::format("the sum of the energy columns of the row, {}", sum));
                }
            }
        } else {
            e.energy_normal = static_cast<float>(t.number(row, *energy, "a finite energy in J"));
        }
        if (!(e.energy() >= 0.0f)) {
            t.fail(row,
                   energy ? *energy : (normal ? *normal : (tangential ? *tangential : *rolling)),
                   "a total energy >= 0 J");
        }
        if (speed) {
            e.impact_speed = static_cast<float>(t.number(row, *speed, "a speed >= 0 in m/s"));
            if (e.impact_speed < 0.0f) {
                t.fail(row, *speed, "a speed >= 0 in m/s");
            }
        }
        if (kind) {
            const auto& k = row.cells[*kind];
            if (k == "closed" || k == "0") {
                e.kind = schema::EventKind::closed;
            } else if (k == "segment" || k == "1") {
                e.kind = schema::EventKind::segment;
            } else {
                t.fail(row, *kind, "closed (0) or segment (1)");
            }
        }
        events.push_back(e);
    }
    std::stable_sort(events.begin(), events.end(),
                     [](const auto& a, const auto& b) { return a.time < b.time; });
    return events;
}

std::vector<schema::Frame> import_frames(const CsvTable& t, schema::RunMeta& meta) {
    const auto time = t.require("time", "s");
    const auto id = t.require("id", "particle id, an integer >= 0");
    const auto species = t.require("species", "species name");
    const std::size_t pos[3] = {t.require("x", "m"), t.require("y", "m"), t.require("z", "m")};
    const std::optional<std::size_t> vel[3] = {t.column("vx"), t.column("vy"), t.column("vz")};
    const auto radius = t.column("radius");
    struct P {
        double time;
        std::uint32_t id;
        std::size_t row;
    };
    std::vector<P> order;
    std::map<std::uint32_t, std::pair<int, float>> particles; // id -> species, radius
    for (std::size_t r = 0; r < t.rows().size(); ++r) {
        const auto& row = t.rows()[r];
        const auto pid = static_cast<std::uint32_t>(t.integer(row, id, 0, 0xFFFFFFFEll));
        const int s = species_index(meta, row.cells[species]);
        if (s < 0) {
            t.fail(row, species, "a species of the run: " + species_list(meta, false));
        }
        float rad = static_cast<float>(0.5 * meta.species[static_cast<std::size_t>(s)].diameter);
        if (radius) {
            rad = static_cast<float>(t.number(row, *radius, "a radius > 0 in m"));
            if (!(rad > 0.0f)) {
                t.fail(row, *radius, "a radius > 0 in m");
            }
        }
        const auto [it, fresh] = particles.emplace(pid, std::make_pair(s, rad));
        if (!fresh && it->second.first != s) {
            t.fail(row, species,
                   fmt::format("the species particle {} has in the rows before, {}", pid,
                               meta.species[static_cast<std::size_t>(it->second.first)].name));
        }
        order.push_back({t.number(row, time, "a finite time in s"), pid, r});
    }
    std::stable_sort(order.begin(), order.end(), [](const P& a, const P& b) {
        return a.time < b.time || (a.time == b.time && a.id < b.id);
    });
    std::map<std::uint32_t, std::size_t> slot; // id -> position in the particle table
    for (const auto& [pid, sr] : particles) {
        slot.emplace(pid, meta.particles.species.size());
        meta.particles.species.push_back(static_cast<std::uint8_t>(sr.first));
        meta.particles.radius.push_back(sr.second);
    }
    const std::size_t n = particles.size();
    std::vector<schema::Frame> frames;
    for (std::size_t k = 0; k < order.size();) {
        std::size_t end = k;
        while (end < order.size() && order[end].time == order[k].time) {
            ++end;
        }
        const auto& first = t.rows()[order[k].row];
        for (std::size_t j = k + 1; j < end; ++j) {
            if (order[j].id == order[j - 1].id) {
                t.fail(t.rows()[order[j].row], id,
                       fmt::format("each particle once per frame (particle {} appears twice at "
                                   "t = {})",
                                   order[j].id, order[j].time));
            }
        }
        if (end - k != n) {
            t.fail(first, time,
                   fmt::format("a frame holding all {} particles (the frame at t = {} holds {})", n,
                               order[k].time, end - k));
        }
        schema::Frame f;
        f.time = order[k].time;
        f.position.assign(3 * n, 0.0f);
        f.velocity.assign(3 * n, 0.0f);
        for (std::size_t j = k; j < end; ++j) {
            const auto& row = t.rows()[order[j].row];
            const auto s = slot.at(order[j].id);
            for (int c = 0; c < 3; ++c) {
                f.position[3 * s + c] = static_cast<float>(t.number(row, pos[c]));
                if (vel[c]) {
                    f.velocity[3 * s + c] = static_cast<float>(t.number(row, *vel[c]));
                }
            }
        }
        frames.push_back(std::move(f));
        k = end;
    }
    return frames;
}

} // namespace drumbeat::analyzer::app
