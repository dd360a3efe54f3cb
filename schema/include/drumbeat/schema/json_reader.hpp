#pragma once
/// @file json_reader.hpp
/// JsonReader: strict, typed access to one JSON object of a scene file, for SceneLoader.
///
/// Every accessor records the key it was asked for; finish() then rejects any key of the object
/// that nobody asked for (with "did you mean" when a known key is within edit distance 2).
/// Every failure throws ConfigError whose pointer() is the RFC 6901 pointer of the bad key and
/// whose message is one line: "<source>: <what is wrong>; allowed: <what is allowed>".
#include "drumbeat/schema/scene.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::schema {

/// A closed/open interval for a number; either bound may be absent.
struct Range {
    std::optional<double> lo;
    std::optional<double> hi;
    bool lo_open = false;
    bool hi_open = false;

    static Range positive() { return {0.0, std::nullopt, true, false}; }
    static Range non_negative() { return {0.0, std::nullopt, false, false}; }
    static Range open_closed(double a, double b) { return {a, b, true, false}; }
    static Range open(double a, double b) { return {a, b, true, true}; }
    static Range closed(double a, double b) { return {a, b, false, false}; }
    static Range any() { return {}; }

    [[nodiscard]] bool contains(double x) const;
    /// "> 0", ">= 0", "(0, 1]", "any number".
    [[nodiscard]] std::string describe() const;
};

class JsonReader {
public:
    /// `value` must outlive the reader. `pointer` is the pointer of `value` ("" for the root).
    JsonReader(const nlohmann::json& value, std::string pointer, std::string source);

    /// Throws ConfigError(pointer, "<source>: <detail>").
    [[noreturn]] void fail(const std::string& pointer, const std::string& detail) const;
    [[noreturn]] static void fail(const std::string& source, const std::string& pointer,
                                  const std::string& detail);

    [[nodiscard]] const std::string& pointer() const noexcept { return m_pointer; }
    [[nodiscard]] const std::string& source() const noexcept { return m_source; }
    [[nodiscard]] const nlohmann::json& value() const noexcept { return m_value; }
    /// Pointer of a child key of this object.
    [[nodiscard]] std::string child(std::string_view key) const;

    [[nodiscard]] bool has(std::string_view key);
    /// The raw child (marks it known); throws if missing. `what` describes the expected value.
    [[nodiscard]] const nlohmann::json& require(std::string_view key, std::string_view what);

    [[nodiscard]] double number(std::string_view key, const Range& range, std::string_view unit);
    [[nodiscard]] double number_or(std::string_view key, double fallback, const Range& range,
                                   std::string_view unit);
    [[nodiscard]] std::optional<double> optional_number(std::string_view key, const Range& range,
                                                        std::string_view unit);
    [[nodiscard]] std::string string(std::string_view key);
    [[nodiscard]] std::string string_or(std::string_view key, std::string fallback);
    [[nodiscard]] bool boolean_or(std::string_view key, bool fallback);
    [[nodiscard]] std::uint64_t unsigned_or(std::string_view key, std::uint64_t fallback);
    [[nodiscard]] Vec3d vec3_or(std::string_view key, const Vec3d& fallback, std::string_view unit);
    /// A child object (required / optional).
    [[nodiscard]] JsonReader object(std::string_view key);
    [[nodiscard]] std::optional<JsonReader> optional_object(std::string_view key);
    /// A child array (required).
    [[nodiscard]] const nlohmann::json& array(std::string_view key, std::string_view what);

    /// Rejects keys nobody asked for. Call after reading every key of the object.
    void finish() const;

    // Free-standing checks on a value at a pointer (for array elements).
    static double as_number(const nlohmann::json& v, const std::string& source,
                            const std::string& pointer, const Range& range, std::string_view unit);
    static Vec3d as_vec3(const nlohmann::json& v, const std::string& source,
                         const std::string& pointer, std::string_view unit);
    static const nlohmann::json& as_object(const nlohmann::json& v, const std::string& source,
                                           const std::string& pointer);
    /// Short rendering of a value for messages (at most ~60 characters).
    static std::string show(const nlohmann::json& v);
    static std::string type_name(const nlohmann::json& v);
    /// "TYPE VALUE" of a value that has the wrong type ("null" alone for null).
    static std::string got(const nlohmann::json& v);
    /// `text` with control characters written as JSON escapes ("\n", "\u0001"), so that a key
    /// or value from the input cannot break a one-line message.
    static std::string printable(std::string_view text);
    /// RFC 6901 escaping of one reference token ('~' -> "~0", '/' -> "~1").
    static std::string escape(std::string_view token);
    /// The closest candidate within edit distance 2, if any.
    static std::optional<std::string> closest(std::string_view word,
                                              const std::vector<std::string>& candidates);

private:
    const nlohmann::json& m_value;
    std::string m_pointer;
    std::string m_source;
    std::set<std::string, std::less<>> m_known;
};

} // namespace drumbeat::schema
