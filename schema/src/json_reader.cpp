#include "drumbeat/schema/json_reader.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace drumbeat::schema {

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) {
        row[j] = j;
    }
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

std::string with_unit(std::string_view unit) {
    return unit.empty() ? std::string{} : fmt::format(" {}", unit);
}

} // namespace

bool Range::contains(double x) const {
    if (!std::isfinite(x)) {
        return false;
    }
    if (lo && (lo_open ? !(x > *lo) : !(x >= *lo))) {
        return false;
    }
    if (hi && (hi_open ? !(x < *hi) : !(x <= *hi))) {
        return false;
    }
    return true;
}

std::string Range::describe() const {
    if (lo && hi) {
        return fmt::format("{}{}, {}{}", lo_open ? '(' : '[', *lo, *hi, hi_open ? ')' : ']');
    }
    if (lo) {
        return fmt::format("{} {}", lo_open ? ">" : ">=", *lo);
    }
    if (hi) {
        return fmt::format("{} {}", hi_open ? "<" : "<=", *hi);
    }
    return "any finite number";
}

JsonReader::JsonReader(const nlohmann::json& value, std::string pointer, std::string source)
    : m_value(value), m_pointer(std::move(pointer)), m_source(std::move(source)) {
    as_object(value, m_source, m_pointer);
}

void JsonReader::fail(const std::string& pointer, const std::string& detail) const {
    fail(m_source, pointer, detail);
}

void JsonReader::fail(const std::string& source, const std::string& pointer,
                      const std::string& detail) {
    throw ConfigError(printable(pointer), printable(fmt::format("{}: {}", source, detail)));
}

std::string JsonReader::printable(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\n') {
            out += "\\n";
        } else if (c == '\r') {
            out += "\\r";
        } else if (c == '\t') {
            out += "\\t";
        } else if (u < 0x20 || u == 0x7f) {
            out += fmt::format("\\u{:04x}", u);
        } else {
            out += c;
        }
    }
    return out;
}

std::string JsonReader::child(std::string_view key) const {
    return m_pointer + "/" + escape(key);
}

bool JsonReader::has(std::string_view key) {
    m_known.emplace(key);
    return m_value.contains(key);
}

const nlohmann::json& JsonReader::require(std::string_view key, std::string_view what) {
    if (!has(key)) {
        fail(child(key), fmt::format("required key \"{}\" is missing; allowed: {}", key, what));
    }
    return m_value.at(std::string(key));
}

double JsonReader::as_number(const nlohmann::json& v, const std::string& source,
                             const std::string& pointer, const Range& range,
                             std::string_view unit) {
    if (!v.is_number()) {
        fail(source, pointer,
             fmt::format("expected a number, got {}; allowed: {}{}", got(v), range.describe(),
                         with_unit(unit)));
    }
    const double x = v.get<double>();
    if (!range.contains(x)) {
        fail(source, pointer,
             fmt::format("value {} is out of range; allowed: {}{}", show(v), range.describe(),
                         with_unit(unit)));
    }
    return x;
}

Vec3d JsonReader::as_vec3(const nlohmann::json& v, const std::string& source,
                          const std::string& pointer, std::string_view unit) {
    if (!v.is_array() || v.size() != 3) {
        fail(source, pointer,
             fmt::format("expected an array of 3 numbers, got {}; allowed: [x, y, z]{}", got(v),
                         with_unit(unit)));
    }
    Vec3d out{};
    for (std::size_t k = 0; k < 3; ++k) {
        out[k] = as_number(v[k], source, fmt::format("{}/{}", pointer, k), Range::any(), unit);
    }
    return out;
}

const nlohmann::json& JsonReader::as_object(const nlohmann::json& v, const std::string& source,
                                            const std::string& pointer) {
    if (!v.is_object()) {
        fail(source, pointer, fmt::format("expected an object, got {}; allowed: {{...}}", got(v)));
    }
    return v;
}

double JsonReader::number(std::string_view key, const Range& range, std::string_view unit) {
    const auto& v = require(key, fmt::format("a number, {}{}", range.describe(), with_unit(unit)));
    return as_number(v, m_source, child(key), range, unit);
}

double JsonReader::number_or(std::string_view key, double fallback, const Range& range,
                             std::string_view unit) {
    return optional_number(key, range, unit).value_or(fallback);
}

std::optional<double> JsonReader::optional_number(std::string_view key, const Range& range,
                                                  std::string_view unit) {
    if (!has(key)) {
        return std::nullopt;
    }
    return as_number(m_value.at(std::string(key)), m_source, child(key), range, unit);
}

std::string JsonReader::string(std::string_view key) {
    const auto& v = require(key, "a string");
    if (!v.is_string()) {
        fail(child(key), fmt::format("expected a string, got {}; allowed: a string", got(v)));
    }
    return v.get<std::string>();
}

std::string JsonReader::string_or(std::string_view key, std::string fallback) {
    return has(key) ? string(key) : std::move(fallback);
}

bool JsonReader::boolean_or(std::string_view key, bool fallback) {
    if (!has(key)) {
        return fallback;
    }
    const auto& v = m_value.at(std::string(key));
    if (!v.is_boolean()) {
        fail(child(key), fmt::format("expected a boolean, got {}; allowed: true or false", got(v)));
    }
    return v.get<bool>();
}

std::uint64_t JsonReader::unsigned_or(std::string_view key, std::uint64_t fallback) {
    if (!has(key)) {
        return fallback;
    }
    const auto& v = m_value.at(std::string(key));
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) {
        fail(child(key),
             fmt::format("expected a non-negative integer, got {}; allowed: 0 to 2^64-1", got(v)));
    }
    return v.get<std::uint64_t>();
}

Vec3d JsonReader::vec3_or(std::string_view key, const Vec3d& fallback, std::string_view unit) {
    if (!has(key)) {
        return fallback;
    }
    return as_vec3(m_value.at(std::string(key)), m_source, child(key), unit);
}

JsonReader JsonReader::object(std::string_view key) {
    const auto& v = require(key, "an object");
    return {v, child(key), m_source};
}

std::optional<JsonReader> JsonReader::optional_object(std::string_view key) {
    if (!has(key)) {
        return std::nullopt;
    }
    return JsonReader(m_value.at(std::string(key)), child(key), m_source);
}

const nlohmann::json& JsonReader::array(std::string_view key, std::string_view what) {
    const auto& v = require(key, what);
    if (!v.is_array()) {
        fail(child(key), fmt::format("expected an array, got {}; allowed: {}", got(v), what));
    }
    return v;
}

void JsonReader::finish() const {
    const std::vector<std::string> known(m_known.begin(), m_known.end());
    for (const auto& [key, v] : m_value.items()) {
        if (m_known.contains(key)) {
            continue;
        }
        const auto near = closest(key, known);
        fail(child(key),
             fmt::format("unknown key \"{}\"{}; allowed keys here: {}", key,
                         near ? fmt::format(" (did you mean \"{}\"?)", *near) : std::string{},
                         fmt::join(known, ", ")));
    }
}

std::string JsonReader::show(const nlohmann::json& v) {
    // replace, not throw, on invalid UTF-8: a message must never fail to be made
    std::string s = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    if (s.size() > 60) {
        s = s.substr(0, 57) + "...";
    }
    return s;
}

std::string JsonReader::type_name(const nlohmann::json& v) {
    return v.type_name();
}

std::string JsonReader::got(const nlohmann::json& v) {
    return v.is_null() ? std::string("null") : type_name(v) + " " + show(v);
}

std::string JsonReader::escape(std::string_view token) {
    std::string out;
    for (const char c : token) {
        if (c == '~') {
            out += "~0";
        } else if (c == '/') {
            out += "~1";
        } else {
            out += c;
        }
    }
    return out;
}

std::optional<std::string> JsonReader::closest(std::string_view word,
                                               const std::vector<std::string>& candidates) {
    std::optional<std::string> best;
    std::size_t best_d = 3;
    for (const auto& c : candidates) {
        // a prefix ("speed" for "speed_rpm") counts as distance 1
        const bool prefix = word.size() >= 3 && (c.starts_with(word) || word.starts_with(c));
        const std::size_t d = prefix ? 1 : edit_distance(word, c);
        if (d < best_d) {
            best_d = d;
            best = c;
        }
    }
    return best;
}

} // namespace drumbeat::schema
