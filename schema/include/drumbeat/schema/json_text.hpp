#pragma once
/// @file json_text.hpp
/// parse_json_text: the one way the project turns JSON text from outside (a scene file, a `--set`
/// value, a stream hello, a service request) into a document.
///
/// On top of nlohmann's parser it refuses, before building anything:
///   - nesting deeper than a limit (arrays and objects; nlohmann's parser does not recurse, but
///     dumping or walking a deep document does, and 100000 levels overflow the stack);
///   - a key repeated in one object (the document is ambiguous; nlohmann keeps the last one).
/// Every failure throws JsonTextError (a ConfigError) with a one-line message
/// "<source>: <what is wrong>; allowed: <what is allowed>".
#include "drumbeat/schema/error.hpp"

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace drumbeat::schema {

/// The deepest nesting of arrays and objects a document may have by default. Every format the
/// project reads is at most 4 levels deep; 64 leaves room and stays far from any stack limit.
inline constexpr std::size_t kMaxJsonDepth = 64;

/// What parse_json_text found wrong.
enum class JsonTextProblem {
    syntax,       ///< not valid JSON
    too_deep,     ///< nested deeper than JsonTextOptions::max_depth
    duplicate_key ///< a key given twice in one object
};

class JsonTextError : public ConfigError {
public:
    JsonTextError(JsonTextProblem problem, std::string pointer, const std::string& message)
        : ConfigError(std::move(pointer), message), m_problem(problem) {}
    [[nodiscard]] JsonTextProblem problem() const noexcept { return m_problem; }

private:
    JsonTextProblem m_problem;
};

struct JsonTextOptions {
    /// Deepest allowed nesting: 1 for `[]` or `{}`, 2 for `[[]]`, 0 for a bare scalar.
    std::size_t max_depth = kMaxJsonDepth;
    /// Refuse a key given twice in one object (the error's pointer() names the second one).
    bool reject_duplicate_keys = true;
    /// The "allowed: ..." part of a syntax error.
    std::string allowed = "valid JSON (RFC 8259)";
};

/// Parses `text` as one JSON document. `source` names it in messages ("scene.json", "--set
/// drum.diameter", "hello message"). Throws JsonTextError:
///   syntax:        "<source>: not valid JSON at line L, column C: <parser detail>; allowed:
///   <allowed>" too_deep:      "<source>: JSON nested D levels deep (level <max+1> reached at line
///   L, column
///                  C); allowed: at most <max> levels of nested arrays and objects"
///   duplicate_key: "<source>: duplicate key \"k\" in one object; allowed: each key at most once
///                  per object" — pointer() is the RFC 6901 pointer of the repeated key, and
///                  what() starts "<pointer>: " like every ConfigError with a pointer.
[[nodiscard]] nlohmann::json parse_json_text(std::string_view text, std::string_view source,
                                             const JsonTextOptions& options = {});

/// The nesting depth of `text`: the most arrays and objects open at once, counting brackets
/// outside strings (exact for valid JSON; a bound for invalid text). Linear, no recursion.
[[nodiscard]] std::size_t json_nesting_depth(std::string_view text);

} // namespace drumbeat::schema
