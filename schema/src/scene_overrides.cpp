// SceneLoader's `--set KEY=VALUE` overrides (scene_loader.hpp).
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/json_reader.hpp"
#include "drumbeat/schema/json_text.hpp"
#include "drumbeat/schema/scene_loader.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <optional>
#include <vector>

namespace drumbeat::schema {

namespace {

using nlohmann::json;

/// The unescaped reference tokens of a valid RFC 6901 pointer ("/a~1b/0" -> {"a/b", "0"}).
std::vector<std::string> tokens_of(const std::string& pointer) {
    std::vector<std::string> out;
    std::size_t start = 1;
    while (start <= pointer.size()) {
        const std::size_t slash = std::min(pointer.find('/', start), pointer.size());
        std::string t;
        for (std::size_t i = start; i < slash; ++i) {
            if (pointer[i] == '~' && i + 1 < slash) {
                t += pointer[i + 1] == '1' ? '/' : '~';
                ++i;
            } else {
                t += pointer[i];
            }
        }
        out.push_back(std::move(t));
        start = slash + 1;
    }
    return out;
}

/// The index `token` names in `array`, or nothing when it is not a decimal index below its size.
std::optional<std::size_t> array_index(const json& array, const std::string& token) {
    const bool digits =
        !token.empty() && token.size() <= 18 &&
        std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
        (token.size() == 1 || token.front() != '0');
    if (!digits) {
        return std::nullopt;
    }
    const std::size_t k = std::stoull(token);
    return k < array.size() ? std::optional<std::size_t>(k) : std::nullopt;
}

std::string index_range(const json& array) {
    return array.empty() ? std::string("none, the array is empty")
                         : fmt::format("0 to {}", array.size() - 1);
}

/// The value of an override: JSON when it parses, else the text as a string. Too deep or with a
/// repeated key is an error at `pointer` (not a string: the user meant JSON).
json override_value(std::string_view value, const std::string& src, const std::string& pointer) {
    try {
        return parse_json_text(value, src);
    } catch (const JsonTextError& e) {
        if (e.problem() == JsonTextProblem::syntax) {
            json text = std::string(value);
            try {
                (void)text.dump(); // /meta/scene stores it: it must be valid UTF-8
            } catch (const json::type_error&) {
                JsonReader::fail(src, pointer,
                                 "the value is neither JSON nor valid UTF-8 text; allowed: a "
                                 "JSON value, or UTF-8 text taken as a string");
            }
            return text;
        }
        std::string msg = e.what();
        if (!e.pointer().empty() && msg.starts_with(e.pointer() + ": ")) {
            msg.erase(0, e.pointer().size() + 2);
        }
        throw ConfigError(pointer + e.pointer(), msg);
    }
}

} // namespace

std::string SceneLoader::to_pointer(std::string_view key) {
    if (key.empty() || key.front() == '/') {
        return std::string(key);
    }
    std::string out;
    std::size_t start = 0;
    while (start <= key.size()) {
        const std::size_t dot = std::min(key.find('.', start), key.size());
        out.push_back('/');
        out.append(JsonReader::escape(key.substr(start, dot - start)));
        start = dot + 1;
    }
    return out;
}

void SceneLoader::apply_override(json& doc, std::string_view key, std::string_view value) {
    const std::string pointer = to_pointer(key);
    const std::string src = fmt::format("--set {}", key);
    if (pointer.empty()) {
        JsonReader::fail(src, "",
                         "empty key; allowed: a dotted path such as drum.speed_rpm or a "
                         "JSON pointer such as /drum/speed_rpm");
    }
    try {
        (void)json::json_pointer(pointer);
    } catch (const json::exception&) {
        JsonReader::fail(src, "",
                         fmt::format("\"{}\" is not a valid JSON pointer; allowed: "
                                     "/a/b with ~0 for '~' and ~1 for '/'",
                                     pointer));
    }
    json parsed = override_value(value, src, pointer);
    const std::vector<std::string> tokens = tokens_of(pointer);
    // Walk to the parent by hand: every step names the key it could not follow (nlohmann's
    // pointer lookup throws its own out_of_range text on an index such as 99999999999999999999).
    json* holder = &doc;
    std::string at;
    for (std::size_t k = 0; k + 1 < tokens.size(); ++k) {
        const std::string& t = tokens[k];
        const std::string next = at + "/" + JsonReader::escape(t);
        json* child = nullptr;
        if (holder->is_object() && holder->contains(t)) {
            child = &(*holder)[t];
        } else if (holder->is_array()) {
            if (const auto i = array_index(*holder, t)) {
                child = &(*holder)[*i];
            } else {
                JsonReader::fail(src, next,
                                 fmt::format("no such object or array in the scene; allowed: an "
                                             "index {} at {}",
                                             index_range(*holder), at.empty() ? "/" : at));
            }
        }
        if (child == nullptr || !(child->is_object() || child->is_array())) {
            JsonReader::fail(src, next,
                             "no such object or array in the scene; allowed: a path to an "
                             "existing key (see docs/SCENE_FORMAT.md)");
        }
        holder = child;
        at = next;
    }
    const std::string& last = tokens.back();
    if (holder->is_array()) {
        const auto i = array_index(*holder, last);
        if (!i) {
            JsonReader::fail(src, pointer,
                             fmt::format("no element \"{}\" in an array of {}; allowed: {}", last,
                                         holder->size(), index_range(*holder)));
        }
        (*holder)[*i] = std::move(parsed);
        return;
    }
    if (!holder->is_object()) {
        JsonReader::fail(src, at,
                         "no such object or array in the scene; allowed: a path to an existing "
                         "key (see docs/SCENE_FORMAT.md)");
    }
    if (holder->contains(last)) {
        (*holder)[last] = std::move(parsed);
        return;
    }
    // A new key: keep it only if the format knows it (a trial parse reports unknown keys and bad
    // values at exactly this pointer; errors elsewhere are left for the real load).
    (*holder)[last] = std::move(parsed);
    try {
        (void)parse(doc, src);
    } catch (const ConfigError& e) {
        if (e.pointer() == pointer) {
            holder->erase(last);
            throw;
        }
    } catch (...) {
        holder->erase(last);
        throw;
    }
}

void SceneLoader::apply_assignment(json& doc, std::string_view assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string_view::npos) {
        JsonReader::fail(fmt::format("--set {}", assignment), "",
                         "expected KEY=VALUE; allowed: e.g. --set drum.speed_rpm=80");
    }
    const std::string_view key = assignment.substr(0, eq);
    try {
        apply_override(doc, key, assignment.substr(eq + 1));
    } catch (const json::exception& e) {
        // not expected (the path is followed by hand), but never nlohmann's text with exit 1
        std::string detail = e.what();
        if (const auto p = detail.find("] "); p != std::string::npos) {
            detail.erase(0, p + 2);
        }
        JsonReader::fail(fmt::format("--set {}", key), to_pointer(key),
                         fmt::format("cannot apply the override: {}; allowed: a path to an "
                                     "existing key (see docs/SCENE_FORMAT.md)",
                                     detail));
    }
}

} // namespace drumbeat::schema
