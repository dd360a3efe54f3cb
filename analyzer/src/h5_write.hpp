#pragma once
/// @file h5_write.hpp
/// Small HDF5 writing helpers shared by the analyzer's HDF5 outputs (rrte_h5_output.cpp,
/// json_h5_output.cpp): an owning identifier, status checks that throw IoError, string and
/// scalar attributes, and a whole-dataset write.
#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <hdf5.h>
#include <string>
#include <vector>

namespace drumbeat::analyzer::h5w {

/// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
public:
    Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : m_id(id), m_close(close) {
        if (id < 0) {
            throw IoError(what);
        }
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { m_close(m_id); }
    [[nodiscard]] hid_t get() const noexcept { return m_id; }

private:
    hid_t m_id;
    herr_t (*m_close)(hid_t);
};

inline void check(herr_t status, const std::string& what) {
    if (status < 0) {
        throw IoError(what);
    }
}

inline void attr_string(hid_t obj, const char* name, const std::string& value,
                        const std::string& file) {
    const Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
    check(H5Tset_size(type.get(), std::max<std::size_t>(1, value.size())), "H5Tset_size");
    check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "H5Tset_strpad");
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
    const Handle attr(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose, fmt::format("cannot write attribute {} in {}", name, file));
    const std::string padded = value.empty() ? std::string(1, '\0') : value;
    check(H5Awrite(attr.get(), type.get(), padded.data()), "H5Awrite " + std::string(name));
}

template <typename T>
void attr_scalar(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, T value,
                 const std::string& file) {
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
    const Handle attr(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose, fmt::format("cannot write attribute {} in {}", name, file));
    check(H5Awrite(attr.get(), mem_type, &value), "H5Awrite " + std::string(name));
}

template <typename T>
void dataset(hid_t group, const char* name, const std::vector<hsize_t>& dims, hid_t file_type,
             hid_t mem_type, const std::vector<T>& data, const std::string& file) {
    const Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                       H5Sclose, "H5Screate_simple");
    const Handle set(
        H5Dcreate2(group, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        H5Dclose, fmt::format("cannot create dataset {} in {}", name, file));
    if (!data.empty()) {
        check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
              fmt::format("cannot write dataset {} in {}", name, file));
    }
}

} // namespace drumbeat::analyzer::h5w
