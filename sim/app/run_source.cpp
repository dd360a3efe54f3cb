#include "run_source.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/sim/simulation_checkpoint.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace drumbeat::sim::app {

namespace {

/// Runs `read` (which reads the file `path`), every failure as one ConfigError.
template <class Read>
auto read_file(const std::string& path, Read read) {
    try {
        return read();
    } catch (const SchemaMismatch& e) {
        throw ConfigError("", fmt::format("{}: {}", path, e.what()));
    } catch (const IoError& e) {
        throw ConfigError("", fmt::format("{}: cannot open it (missing, not a run file, or "
                                          "held by another process): {}",
                                          path, e.what()));
    }
}

/// The file's meta and its checkpoints' clocks (their arrays unread: each checkpoint of a large
/// bed holds about 1 kB a particle, and a run reads the one it starts from alone).
RunSource read_source(const std::string& path, std::vector<schema::Checkpoint>& all) {
    RunSource source;
    source.path = path;
    read_file(path, [&] {
        {
            const auto reader = schema::RunFileReader::open(path);
            source.meta = reader.meta();
        }
        all = schema::read_checkpoints(path, false);
        return 0;
    });
    if (all.empty()) {
        throw ConfigError("", fmt::format("{}: the run file has no checkpoint (it was written "
                                          "with output.checkpoint_interval = 0, or killed "
                                          "before its first one)",
                                          path));
    }
    return source;
}

/// The checkpoint of `sequence` with its arrays (`names`: only those; `by_rows`: those a restore
/// reads by rows left in the file).
schema::Checkpoint read_one(const std::string& path, std::uint64_t sequence,
                            const std::vector<std::string>& names = {}, bool by_rows = false) {
    return read_file(path, [&] {
        const std::function<bool(const std::string&)> deferred =
            by_rows ? std::function<bool(const std::string&)>(SimulationCheckpoint::read_by_rows)
                    : nullptr;
        return schema::read_checkpoint(path, sequence, names, SimulationCheckpoint::sparse_arrays(),
                                       deferred);
    });
}

nlohmann::json parent_scene(const RunSource& source) {
    try {
        return nlohmann::json::parse(source.meta.scene_json);
    } catch (const std::exception& e) {
        throw ConfigError("",
                          fmt::format("{}: /meta/scene does not parse: {}", source.path, e.what()));
    }
}

void same_value(const nlohmann::json& parent, const nlohmann::json& child, const char* pointer,
                const std::string& path) {
    const nlohmann::json::json_pointer p(pointer);
    const bool in_parent = parent.contains(p);
    const bool in_child = child.contains(p);
    if (in_parent != in_child || (in_parent && parent.at(p) != child.at(p))) {
        throw ConfigError(pointer, fmt::format("{} where the parent run {} has {}; it cannot "
                                               "change in a run branched from a saved state",
                                               in_child ? child.at(p).dump() : "none", path,
                                               in_parent ? parent.at(p).dump() : "none"));
    }
}

} // namespace

RunSource open_resume(const std::string& path, std::optional<double> duration, schema::Scene& scene,
                      bool by_rows) {
    std::vector<schema::Checkpoint> all;
    RunSource source = read_source(path, all);
    source.checkpoint = read_one(path, all.back().sequence, {}, by_rows);
    nlohmann::json doc = parent_scene(source);
    if (duration) {
        if (*duration < source.checkpoint.time) {
            throw ConfigError("", fmt::format("{}: --duration {} s ends before the checkpoint the "
                                              "run resumes from (t = {:.6g} s)",
                                              path, *duration, source.checkpoint.time));
        }
        schema::SceneLoader::apply_override(doc, "time.duration", fmt::format("{}", *duration));
    }
    scene = schema::SceneLoader::parse(doc, path + " (/meta/scene)");
    scene.source_text = source.meta.scene_source;
    return source;
}

RunSource open_branch(const std::string& path, std::optional<double> at, const schema::Scene& scene,
                      bool by_rows) {
    std::vector<schema::Checkpoint> all;
    RunSource source = read_source(path, all);
    const schema::Checkpoint* pick = nullptr;
    // A checkpoint for time T is taken at the first step at or after T, so it lies up to one
    // time step after T: `--at T` takes it (the one kept at 25 s of a run is at 25.0000027 s).
    for (const auto& cp : all) { // oldest first
        double slack = 0.0;
        if (at && cp.time > *at) { // within a step after T? (its time step alone is read)
            const auto step = read_one(path, cp.sequence, {"time_step"});
            slack = step.has("time_step") ? step.get_value<double>("time_step") : 0.0;
        }
        if (!at || cp.time <= *at + slack) {
            pick = &cp;
        }
    }
    if (pick == nullptr) {
        std::string times;
        for (const auto& cp : all) {
            times += fmt::format("{}{:.9g} s", times.empty() ? "" : ", ", cp.time);
        }
        throw ConfigError("", fmt::format("{}: no checkpoint at or before --at {} s (it keeps "
                                          "{})",
                                          path, *at, times));
    }
    source.checkpoint = read_one(path, pick->sequence, {}, by_rows);
    const nlohmann::json parent = parent_scene(source);
    const nlohmann::json& child = scene.source;
    for (const char* key : {"/species", "/materials", "/drum/diameter", "/drum/length",
                            "/drum/material", "/stiffness", "/gravity", "/particles"}) {
        same_value(parent, child, key, path);
    }
    const auto counts =
        SimulationCheckpoint::species_counts(source.checkpoint, scene.species.size());
    std::vector<std::size_t> wanted;
    if (!scene.particles.empty()) {
        wanted.assign(scene.species.size(), 0);
        for (const auto& p : scene.particles) {
            ++wanted[static_cast<std::size_t>(p.species)];
        }
    } else {
        const schema::SceneFigures figures(scene);
        for (const auto& s : figures.species()) {
            wanted.push_back(s.count);
        }
    }
    if (wanted != counts) {
        throw ConfigError("/composition",
                          fmt::format("the scene fills {} particles where the "
                                      "parent run {} has {}; particle counts cannot change in a "
                                      "branch",
                                      fmt::join(wanted, "+"), path, fmt::join(counts, "+")));
    }
    return source;
}

} // namespace drumbeat::sim::app
