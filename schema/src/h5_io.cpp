#include "h5_io.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cstring>
#include <fmt/format.h>

namespace drumbeat::schema {

namespace {

std::string at(const std::string& where, const char* name) {
    return fmt::format("{}, '{}'", where, name);
}

/// A fixed-length, NUL-padded UTF-8 string type of `size` bytes (at least 1).
H5Handle string_type(std::size_t size, const std::string& where) {
    H5Handle type = H5Handle::type(H5Tcopy(H5T_C_S1), where);
    h5_check(H5Tset_size(type.get(), std::max<std::size_t>(size, 1)), "H5Tset_size", where);
    h5_check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "H5Tset_strpad", where);
    h5_check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset", where);
    return type;
}

/// Packs strings into n × width bytes, NUL-padded.
std::vector<char> pack(const std::vector<std::string>& values, std::size_t width) {
    std::vector<char> buffer(values.size() * width, '\0');
    for (std::size_t k = 0; k < values.size(); ++k) {
        std::memcpy(buffer.data() + k * width, values[k].data(), values[k].size());
    }
    return buffer;
}

std::size_t longest(const std::vector<std::string>& values) {
    std::size_t width = 1;
    for (const auto& v : values) {
        width = std::max(width, v.size());
    }
    return width;
}

/// Reads `count` fixed-length strings from a dataset or attribute whose type is `file_type`.
template <class ReadFn>
std::vector<std::string> unpack_read(hid_t file_type, std::size_t count, const std::string& where,
                                     ReadFn read) {
    if (H5Tget_class(file_type) != H5T_STRING) {
        throw SchemaMismatch(fmt::format("{} is not a string", where));
    }
    if (h5_check(H5Tis_variable_str(file_type), "H5Tis_variable_str", where) > 0) {
        throw SchemaMismatch(fmt::format("{} is a variable-length string; schema v1 stores "
                                         "fixed-length strings",
                                         where));
    }
    const std::size_t width = H5Tget_size(file_type);
    const H5Handle mem_type = string_type(width, where);
    std::vector<char> buffer(count * width + 1, '\0');
    read(mem_type.get(), buffer.data());
    std::vector<std::string> values(count);
    for (std::size_t k = 0; k < count; ++k) {
        const char* begin = buffer.data() + k * width;
        values[k].assign(begin, strnlen(begin, width));
    }
    return values;
}

std::size_t space_size(hid_t space, const std::string& where) {
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    if (n < 0) {
        h5_fail("H5Sget_simple_extent_npoints", where);
    }
    return static_cast<std::size_t>(n);
}

H5Handle open_attribute(hid_t object, const char* name, const std::string& where) {
    if (!h5_has_attribute(object, name, where)) {
        throw SchemaMismatch(fmt::format("{}: attribute '{}' is missing", where, name));
    }
    return H5Handle::attribute(H5Aopen(object, name, H5P_DEFAULT), at(where, name));
}

H5Handle open_dataset(hid_t parent, const char* name, const std::string& where) {
    if (!h5_has_link(parent, name, where)) {
        throw SchemaMismatch(fmt::format("{}: dataset '{}' is missing", where, name));
    }
    return H5Handle::dataset(H5Dopen2(parent, name, H5P_DEFAULT), at(where, name));
}

} // namespace

bool h5_has_attribute(hid_t object, const char* name, const std::string& where) {
    return h5_check(H5Aexists(object, name), "H5Aexists", at(where, name)) > 0;
}

bool h5_has_link(hid_t parent, const char* name, const std::string& where) {
    return h5_check(H5Lexists(parent, name, H5P_DEFAULT), "H5Lexists", at(where, name)) > 0;
}

void h5_write_attribute_raw(hid_t object, const char* name, hid_t file_type, hid_t mem_type,
                            const void* values, std::size_t count, bool scalar,
                            const std::string& where) {
    const std::string place = at(where, name);
    if (h5_has_attribute(object, name, where)) {
        // Same type and size: overwrite in place, so the object header keeps its layout (an
        // attribute rewritten at every flush, such as /meta event_count, then changes only its
        // value bytes on disk).
        {
            const H5Handle attr = H5Handle::attribute(H5Aopen(object, name, H5P_DEFAULT), place);
            const H5Handle type = H5Handle::type(H5Aget_type(attr.get()), place);
            const H5Handle space = H5Handle::space(H5Aget_space(attr.get()), place);
            const H5S_class_t kind = H5Sget_simple_extent_type(space.get());
            const bool same_shape =
                scalar ? kind == H5S_SCALAR
                       : kind == H5S_SIMPLE && space_size(space.get(), place) == count;
            if (same_shape && h5_check(H5Tequal(type.get(), file_type), "H5Tequal", place) > 0) {
                if (scalar || count > 0) {
                    h5_check(H5Awrite(attr.get(), mem_type, values), "H5Awrite", place);
                }
                return;
            }
        } // closed before the delete
        h5_check(H5Adelete(object, name), "H5Adelete", place);
    }
    const hsize_t dims[1] = {count};
    const H5Handle space =
        H5Handle::space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, dims, nullptr), place);
    const H5Handle attr = H5Handle::attribute(
        H5Acreate2(object, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), place);
    if (scalar || count > 0) {
        h5_check(H5Awrite(attr.get(), mem_type, values), "H5Awrite", place);
    }
}

std::size_t h5_attribute_size(hid_t object, const char* name, const std::string& where) {
    const H5Handle attr = open_attribute(object, name, where);
    const H5Handle space = H5Handle::space(H5Aget_space(attr.get()), at(where, name));
    return space_size(space.get(), at(where, name));
}

void h5_read_attribute_raw(hid_t object, const char* name, hid_t mem_type, void* values,
                           std::size_t count, const std::string& where) {
    const std::string place = at(where, name);
    const H5Handle attr = open_attribute(object, name, where);
    const H5Handle space = H5Handle::space(H5Aget_space(attr.get()), place);
    const std::size_t n = space_size(space.get(), place);
    if (n != count) {
        throw SchemaMismatch(
            fmt::format("{} holds {} values where {} are expected", place, n, count));
    }
    if (count > 0) {
        h5_check(H5Aread(attr.get(), mem_type, values), "H5Aread", place);
    }
}

void h5_write_string_attribute(hid_t object, const char* name, const std::string& value,
                               const std::string& where) {
    const std::string place = at(where, name);
    const H5Handle type = string_type(value.size(), place);
    const std::vector<char> buffer = pack({value}, std::max<std::size_t>(value.size(), 1));
    h5_write_attribute_raw(object, name, type.get(), type.get(), buffer.data(), 1, true, where);
}

std::string h5_read_string_attribute(hid_t object, const char* name, const std::string& where) {
    const std::string place = at(where, name);
    const H5Handle attr = open_attribute(object, name, where);
    const H5Handle type = H5Handle::type(H5Aget_type(attr.get()), place);
    return unpack_read(type.get(), 1, place, [&](hid_t mem, void* buf) {
        h5_check(H5Aread(attr.get(), mem, buf), "H5Aread", place);
    })[0];
}

void h5_write_string(hid_t parent, const char* name, const std::string& value,
                     const std::string& where) {
    const std::string place = at(where, name);
    const H5Handle type = string_type(value.size(), place);
    const H5Handle space = H5Handle::space(H5Screate(H5S_SCALAR), place);
    const H5Handle dataset = H5Handle::dataset(
        H5Dcreate2(parent, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        place);
    const std::vector<char> buffer = pack({value}, std::max<std::size_t>(value.size(), 1));
    h5_check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()),
             "H5Dwrite", place);
}

std::string h5_read_string(hid_t parent, const char* name, const std::string& where) {
    const std::vector<std::string> values = h5_read_strings(parent, name, where);
    if (values.size() != 1) {
        throw SchemaMismatch(
            fmt::format("{}: {} strings where one is expected", at(where, name), values.size()));
    }
    return values[0];
}

void h5_write_strings(hid_t parent, const char* name, const std::vector<std::string>& values,
                      const std::string& where) {
    const std::string place = at(where, name);
    const std::size_t width = longest(values);
    const H5Handle type = string_type(width, place);
    const hsize_t dims[1] = {values.size()};
    const H5Handle space = H5Handle::space(H5Screate_simple(1, dims, nullptr), place);
    const H5Handle dataset = H5Handle::dataset(
        H5Dcreate2(parent, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        place);
    if (!values.empty()) {
        const std::vector<char> buffer = pack(values, width);
        h5_check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()),
                 "H5Dwrite", place);
    }
}

std::vector<std::string> h5_read_strings(hid_t parent, const char* name, const std::string& where) {
    const std::string place = at(where, name);
    const H5Handle dataset = open_dataset(parent, name, where);
    const H5Handle space = H5Handle::space(H5Dget_space(dataset.get()), place);
    const H5Handle type = H5Handle::type(H5Dget_type(dataset.get()), place);
    const std::size_t n = space_size(space.get(), place);
    return unpack_read(type.get(), n, place, [&](hid_t mem, void* buf) {
        if (n > 0) {
            h5_check(H5Dread(dataset.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf), "H5Dread",
                     place);
        }
    });
}

void h5_write_vector_raw(hid_t parent, const char* name, hid_t file_type, hid_t mem_type,
                         const void* values, std::size_t count, const std::string& where) {
    const std::string place = at(where, name);
    const hsize_t dims[1] = {count};
    const H5Handle space = H5Handle::space(H5Screate_simple(1, dims, nullptr), place);
    const H5Handle dataset = H5Handle::dataset(
        H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        place);
    if (count > 0) {
        h5_check(H5Dwrite(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values),
                 "H5Dwrite", place);
    }
}

std::size_t h5_dataset_length(hid_t parent, const char* name, const std::string& where) {
    const H5Handle dataset = open_dataset(parent, name, where);
    const H5Handle space = H5Handle::space(H5Dget_space(dataset.get()), at(where, name));
    return space_size(space.get(), at(where, name));
}

void h5_read_vector_raw(hid_t parent, const char* name, hid_t mem_type, void* values,
                        std::size_t count, const std::string& where) {
    const std::string place = at(where, name);
    const H5Handle dataset = open_dataset(parent, name, where);
    const H5Handle space = H5Handle::space(H5Dget_space(dataset.get()), place);
    const std::size_t n = space_size(space.get(), place);
    if (n != count) {
        throw SchemaMismatch(
            fmt::format("{} holds {} values where {} are expected", place, n, count));
    }
    if (count > 0) {
        h5_check(H5Dread(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), "H5Dread",
                 place);
    }
}

} // namespace drumbeat::schema
