#pragma once
/// @file h5_write.hpp
/// Small HDF5 writing helpers shared by the analyzer's HDF5 outputs (rrte_h5_output.cpp,
/// json_h5_output.cpp): an owning identifier, status checks that throw IoError, string and
/// scalar attributes, and a whole-dataset write.
#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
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

/// Creates an HDF5 file in memory (the core driver, no backing store) for `path`: HDF5 itself
/// never writes to disk, so a full disk cannot fail one of its writes (a file whose close failed
/// makes the library crash at exit); save_memory_file writes the bytes out.
[[nodiscard]] inline hid_t create_memory_file(const std::filesystem::path& path) {
    const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "H5Pcreate");
    check(H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, 0), "H5Pset_fapl_core");
    return H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
}

/// Writes the image of the in-memory file `file` to `path`; IoError naming it on any failure
/// (the caller removes what was written: OutputFile).
inline void save_memory_file(hid_t file, const std::filesystem::path& path) {
    check(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush " + path.string());
    const ssize_t size = H5Fget_file_image(file, nullptr, 0);
    check(size < 0 ? -1 : 0, "H5Fget_file_image " + path.string());
    std::vector<char> image(static_cast<std::size_t>(size));
    check(H5Fget_file_image(file, image.data(), image.size()) < 0 ? -1 : 0,
          "H5Fget_file_image " + path.string());
    std::FILE* out = std::fopen(path.c_str(), "wb");
    if (out == nullptr) {
        throw IoError(fmt::format("cannot create HDF5 output file {}: {}", path.string(),
                                  std::strerror(errno)));
    }
    const bool wrote = std::fwrite(image.data(), 1, image.size(), out) == image.size();
    const int err = errno;
    const bool closed = std::fclose(out) == 0;
    if (!wrote || !closed) {
        throw IoError(fmt::format("cannot write HDF5 output file {} ({} bytes): {}", path.string(),
                                  image.size(), std::strerror(wrote ? errno : err)));
    }
}

} // namespace drumbeat::analyzer::h5w
