#include "drumbeat/analyzer/json_h5_output.hpp"

#include "drumbeat/schema/h5_tree_writer.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace drumbeat::analyzer {

namespace {

using nlohmann::json;

bool numeric(const json& v) {
    return v.is_number() || v.is_null() || v.is_boolean();
}

double as_double(const json& v) {
    if (v.is_null()) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    return v.is_boolean() ? (v.get<bool>() ? 1.0 : 0.0) : v.get<double>();
}

bool numeric_vector(const json& a) {
    return std::all_of(a.begin(), a.end(), [](const json& v) { return numeric(v); });
}

/// Rows of equal length, all numeric: a matrix.
bool numeric_matrix(const json& a) {
    if (a.empty() || !a.front().is_array()) {
        return false;
    }
    const std::size_t m = a.front().size();
    return std::all_of(a.begin(), a.end(), [&](const json& r) {
        return r.is_array() && r.size() == m && numeric_vector(r);
    });
}

std::string child(const std::string& group, const std::string& name) {
    return group == "/" ? "/" + name : group + "/" + name;
}

void write_value(schema::H5TreeWriter& out, const std::string& group, const std::string& name,
                 const json& v);

void write_object(schema::H5TreeWriter& out, const std::string& group, const json& object) {
    for (auto it = object.begin(); it != object.end(); ++it) {
        std::string key = it.key();
        std::replace(key.begin(), key.end(), '/', '_'); // HDF5 path separator
        write_value(out, group, key, it.value());
    }
}

void write_elements(schema::H5TreeWriter& out, const std::string& group, const json& array) {
    for (std::size_t k = 0; k < array.size(); ++k) {
        const std::string g = child(group, fmt::format("{:03}", k));
        out.group(g);
        write_object(out, g, array[k]);
    }
}

void write_value(schema::H5TreeWriter& out, const std::string& group, const std::string& name,
                 const json& v) {
    const std::string path = child(group, name);
    if (v.is_object()) {
        out.group(path);
        write_object(out, path, v);
    } else if (v.is_string()) {
        out.attribute(group, name, v.get<std::string>());
    } else if (v.is_number_unsigned()) {
        out.attribute<std::uint64_t>(group, name, v.get<std::uint64_t>());
    } else if (v.is_number_integer()) {
        out.attribute<std::int64_t>(group, name, v.get<std::int64_t>());
    } else if (v.is_boolean()) {
        out.attribute<std::uint8_t>(group, name, v.get<bool>() ? 1 : 0);
    } else if (v.is_number() || v.is_null()) {
        out.attribute<double>(group, name, as_double(v));
    } else if (numeric_vector(v)) {
        std::vector<double> data;
        for (const auto& x : v) {
            data.push_back(as_double(x));
        }
        out.dataset<double>(path, {v.size()}, data);
    } else if (numeric_matrix(v)) {
        std::vector<double> data;
        for (const auto& row : v) {
            for (const auto& x : row) {
                data.push_back(as_double(x));
            }
        }
        out.dataset<double>(path, {v.size(), v.front().size()}, data);
    } else if (std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_string(); })) {
        std::vector<std::string> values;
        for (const auto& x : v) {
            values.push_back(x.get<std::string>());
        }
        out.strings(path, values);
    } else if (std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_object(); })) {
        out.group(path);
        write_elements(out, path, v);
    } else {
        out.attribute(group, name, v.dump());
    }
}

} // namespace

void JsonH5Output::write(const std::filesystem::path& path, const nlohmann::json& result) {
    schema::H5TreeWriter out(path);
    out.attribute("/", "format", std::string("drumbeat-analyze json-h5 v1"));
    if (result.is_object()) {
        write_object(out, "/", result);
    } else if (result.is_array() && std::all_of(result.begin(), result.end(),
                                                [](const json& x) { return x.is_object(); })) {
        write_elements(out, "/", result);
    } else {
        write_value(out, "/", "result", result);
    }
    out.save();
}

} // namespace drumbeat::analyzer
