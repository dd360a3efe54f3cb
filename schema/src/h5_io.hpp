#pragma once
/// @file h5_io.hpp
/// Checked helpers for the small objects of a run file: scalar and 1-D attributes, string
/// datasets (fixed-length, NUL-padded, UTF-8: h5py reads them as bytes, h5dump prints them) and
/// small contiguous 1-D datasets. Every failure throws IoError naming the operation and `where`;
/// a missing attribute or dataset a reader needs throws SchemaMismatch.
#include "h5_handle.hpp"

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace drumbeat::schema {

/// Native memory type and little-endian file type of an arithmetic T.
template <class T>
hid_t h5_native_type() {
    if constexpr (std::is_same_v<T, std::uint8_t>) {
        return H5T_NATIVE_UINT8;
    } else if constexpr (std::is_same_v<T, std::uint32_t>) {
        return H5T_NATIVE_UINT32;
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
        return H5T_NATIVE_UINT64;
    } else if constexpr (std::is_same_v<T, std::int32_t>) {
        return H5T_NATIVE_INT32;
    } else if constexpr (std::is_same_v<T, float>) {
        return H5T_NATIVE_FLOAT;
    } else {
        static_assert(std::is_same_v<T, double>, "unsupported HDF5 element type");
        return H5T_NATIVE_DOUBLE;
    }
}

template <class T>
hid_t h5_file_type() {
    if constexpr (std::is_same_v<T, std::uint8_t>) {
        return H5T_STD_U8LE;
    } else if constexpr (std::is_same_v<T, std::uint32_t>) {
        return H5T_STD_U32LE;
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
        return H5T_STD_U64LE;
    } else if constexpr (std::is_same_v<T, std::int32_t>) {
        return H5T_STD_I32LE;
    } else if constexpr (std::is_same_v<T, float>) {
        return H5T_IEEE_F32LE;
    } else {
        static_assert(std::is_same_v<T, double>, "unsupported HDF5 element type");
        return H5T_IEEE_F64LE;
    }
}

bool h5_has_attribute(hid_t object, const char* name, const std::string& where);
bool h5_has_link(hid_t parent, const char* name, const std::string& where);

/// Writes (creating or replacing) a 1-D attribute of `count` values; count 0 with `scalar`
/// writes a scalar attribute holding one value.
void h5_write_attribute_raw(hid_t object, const char* name, hid_t file_type, hid_t mem_type,
                            const void* values, std::size_t count, bool scalar,
                            const std::string& where);
/// Reads an attribute of `count` values (scalar or 1-D); throws SchemaMismatch if absent or
/// of another size.
void h5_read_attribute_raw(hid_t object, const char* name, hid_t mem_type, void* values,
                           std::size_t count, const std::string& where);
/// Number of values in an attribute (1 for a scalar).
std::size_t h5_attribute_size(hid_t object, const char* name, const std::string& where);

template <class T>
void h5_write_attribute(hid_t object, const char* name, T value, const std::string& where) {
    h5_write_attribute_raw(object, name, h5_file_type<T>(), h5_native_type<T>(), &value, 1, true,
                           where);
}

template <class T>
T h5_read_attribute(hid_t object, const char* name, const std::string& where) {
    T value{};
    h5_read_attribute_raw(object, name, h5_native_type<T>(), &value, 1, where);
    return value;
}

template <class T>
void h5_write_array_attribute(hid_t object, const char* name, const std::vector<T>& values,
                              const std::string& where) {
    h5_write_attribute_raw(object, name, h5_file_type<T>(), h5_native_type<T>(), values.data(),
                           values.size(), false, where);
}

template <class T>
std::vector<T> h5_read_array_attribute(hid_t object, const char* name, const std::string& where) {
    std::vector<T> values(h5_attribute_size(object, name, where));
    h5_read_attribute_raw(object, name, h5_native_type<T>(), values.data(), values.size(), where);
    return values;
}

void h5_write_string_attribute(hid_t object, const char* name, const std::string& value,
                               const std::string& where);
std::string h5_read_string_attribute(hid_t object, const char* name, const std::string& where);

/// A scalar string dataset (e.g. /meta/scene).
void h5_write_string(hid_t parent, const char* name, const std::string& value,
                     const std::string& where);
std::string h5_read_string(hid_t parent, const char* name, const std::string& where);

/// A 1-D string dataset (e.g. /meta/pairs).
void h5_write_strings(hid_t parent, const char* name, const std::vector<std::string>& values,
                      const std::string& where);
std::vector<std::string> h5_read_strings(hid_t parent, const char* name, const std::string& where);

/// A small contiguous 1-D numeric dataset (e.g. /particles/radius).
void h5_write_vector_raw(hid_t parent, const char* name, hid_t file_type, hid_t mem_type,
                         const void* values, std::size_t count, const std::string& where);
/// Opens a 1-D dataset and returns its length, for h5_read_vector_raw.
std::size_t h5_dataset_length(hid_t parent, const char* name, const std::string& where);
void h5_read_vector_raw(hid_t parent, const char* name, hid_t mem_type, void* values,
                        std::size_t count, const std::string& where);

template <class T>
void h5_write_vector(hid_t parent, const char* name, const std::vector<T>& values,
                     const std::string& where) {
    h5_write_vector_raw(parent, name, h5_file_type<T>(), h5_native_type<T>(), values.data(),
                        values.size(), where);
}

template <class T>
std::vector<T> h5_read_vector(hid_t parent, const char* name, const std::string& where) {
    std::vector<T> values(h5_dataset_length(parent, name, where));
    h5_read_vector_raw(parent, name, h5_native_type<T>(), values.data(), values.size(), where);
    return values;
}

} // namespace drumbeat::schema
