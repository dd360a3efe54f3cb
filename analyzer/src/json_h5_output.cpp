#include "drumbeat/analyzer/json_h5_output.hpp"

#include "h5_write.hpp"

#include <cmath>
#include <limits>

namespace drumbeat::analyzer {

namespace {

using h5w::Handle;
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

void write_strings(hid_t group, const std::string& name, const json& a, const std::string& file) {
    std::size_t width = 1;
    for (const auto& v : a) {
        width = std::max(width, v.get<std::string>().size());
    }
    std::vector<char> data(a.size() * width, '\0');
    for (std::size_t k = 0; k < a.size(); ++k) {
        const auto s = a[k].get<std::string>();
        std::copy(s.begin(), s.end(), data.begin() + static_cast<std::ptrdiff_t>(k * width));
    }
    const Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
    h5w::check(H5Tset_size(type.get(), width), "H5Tset_size");
    h5w::check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "H5Tset_strpad");
    const hsize_t dims[1] = {a.size()};
    const Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose, "H5Screate_simple");
    const Handle set(H5Dcreate2(group, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT),
                     H5Dclose, fmt::format("cannot create dataset {} in {}", name, file));
    if (!data.empty()) {
        h5w::check(H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
                   fmt::format("cannot write dataset {} in {}", name, file));
    }
}

void write_value(hid_t group, const std::string& name, const json& v, const std::string& file);

void write_object(hid_t group, const json& object, const std::string& file) {
    for (auto it = object.begin(); it != object.end(); ++it) {
        std::string key = it.key();
        std::replace(key.begin(), key.end(), '/', '_'); // HDF5 path separator
        write_value(group, key, it.value(), file);
    }
}

Handle subgroup(hid_t group, const std::string& name, const std::string& file) {
    return Handle(H5Gcreate2(group, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                  fmt::format("cannot create group {} in {}", name, file));
}

void write_elements(hid_t group, const json& array, const std::string& file) {
    for (std::size_t k = 0; k < array.size(); ++k) {
        const Handle g = subgroup(group, fmt::format("{:03}", k), file);
        write_object(g.get(), array[k], file);
    }
}

void write_value(hid_t group, const std::string& name, const json& v, const std::string& file) {
    const char* n = name.c_str();
    if (v.is_object()) {
        const Handle g = subgroup(group, name, file);
        write_object(g.get(), v, file);
    } else if (v.is_string()) {
        h5w::attr_string(group, n, v.get<std::string>(), file);
    } else if (v.is_number_unsigned()) {
        h5w::attr_scalar<std::uint64_t>(group, n, H5T_STD_U64LE, H5T_NATIVE_UINT64,
                                        v.get<std::uint64_t>(), file);
    } else if (v.is_number_integer()) {
        h5w::attr_scalar<std::int64_t>(group, n, H5T_STD_I64LE, H5T_NATIVE_INT64,
                                       v.get<std::int64_t>(), file);
    } else if (v.is_boolean()) {
        h5w::attr_scalar<std::uint8_t>(group, n, H5T_STD_U8LE, H5T_NATIVE_UINT8,
                                       v.get<bool>() ? 1 : 0, file);
    } else if (v.is_number() || v.is_null()) {
        h5w::attr_scalar<double>(group, n, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, as_double(v), file);
    } else if (numeric_vector(v)) {
        std::vector<double> data;
        for (const auto& x : v) {
            data.push_back(as_double(x));
        }
        h5w::dataset(group, n, {v.size()}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, file);
    } else if (numeric_matrix(v)) {
        std::vector<double> data;
        for (const auto& row : v) {
            for (const auto& x : row) {
                data.push_back(as_double(x));
            }
        }
        h5w::dataset(group, n, {v.size(), v.front().size()}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                     data, file);
    } else if (std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_string(); })) {
        write_strings(group, name, v, file);
    } else if (std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_object(); })) {
        const Handle g = subgroup(group, name, file);
        write_elements(g.get(), v, file);
    } else {
        h5w::attr_string(group, n, v.dump(), file);
    }
}

} // namespace

void JsonH5Output::write(const std::filesystem::path& path, const nlohmann::json& result) {
    const std::string file = path.string();
    const Handle f(h5w::create_memory_file(path), H5Fclose,
                   fmt::format("cannot create HDF5 output file {}", file));
    h5w::attr_string(f.get(), "format", "drumbeat-analyze json-h5 v1", file);
    if (result.is_object()) {
        write_object(f.get(), result, file);
    } else if (result.is_array() && std::all_of(result.begin(), result.end(),
                                                [](const json& x) { return x.is_object(); })) {
        write_elements(f.get(), result, file);
    } else {
        write_value(f.get(), "result", result, file);
    }
    h5w::save_memory_file(f.get(), path);
}

} // namespace drumbeat::analyzer
