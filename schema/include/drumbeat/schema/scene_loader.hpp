#pragma once
/// @file scene_loader.hpp
/// SceneLoader: reads a scene file (docs/SCENE_FORMAT.md) into a typed Scene, strictly.
///
/// Strict means: unknown keys, wrong types, missing required keys and out-of-range values are
/// errors; every species pair and species–wall pair needs exactly one interaction; species must
/// fit in the drum; the fill (or the explicit particle list) must fit in the drum. Every error is
/// a ConfigError whose pointer() is the RFC 6901 pointer of the bad key and whose message is one
/// line "<source>: <what is wrong>; allowed: <what is allowed>". Optional keys take the defaults
/// of scene.hpp. Scene::source keeps the JSON as loaded (after --set overrides).
#include "drumbeat/schema/scene.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace drumbeat::schema {

class SceneLoader {
public:
    /// The only scene schema version this build reads.
    static constexpr int kSchemaVersion = 1;

    /// Reads, applies the `--set` overrides (KEY=VALUE strings) in order, and parses.
    /// A file that cannot be read is a ConfigError with an empty pointer (exit code 2).
    [[nodiscard]] static Scene load_file(const std::filesystem::path& path,
                                         const std::vector<std::string>& overrides = {});
    /// Parses JSON text; a syntax error is a ConfigError naming `source_name`, line and column.
    [[nodiscard]] static nlohmann::json parse_text(std::string_view text,
                                                   const std::string& source_name);
    /// Validates a JSON document and builds the Scene. `source_name` is used in messages.
    [[nodiscard]] static Scene parse(const nlohmann::json& doc, const std::string& source_name);

    /// Applies one override. `key` is a dotted path ("drum.speed_rpm", "species.0.diameter") or a
    /// JSON pointer ("/drum/speed_rpm"); `value` is parsed as JSON when it parses, else taken as
    /// a string. The parent must exist; a new leaf key must be one the format knows (checked by
    /// parsing), otherwise ConfigError at the key's pointer.
    static void apply_override(nlohmann::json& doc, std::string_view key, std::string_view value);
    /// Splits "KEY=VALUE" and calls apply_override; ConfigError when there is no '='.
    static void apply_assignment(nlohmann::json& doc, std::string_view assignment);

    /// The JSON pointer a `--set` key names ("drum.speed_rpm" -> "/drum/speed_rpm").
    [[nodiscard]] static std::string to_pointer(std::string_view key);
};

} // namespace drumbeat::schema
