#include "drumbeat/schema/h5_tree_writer.hpp"

#include "drumbeat/schema/error.hpp"
#include "h5_handle.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>

namespace drumbeat::schema {

namespace {

template <typename T>
struct H5Types;
template <>
struct H5Types<double> {
    static hid_t file() { return H5T_IEEE_F64LE; }
    static hid_t memory() { return H5T_NATIVE_DOUBLE; }
};
template <>
struct H5Types<std::uint8_t> {
    static hid_t file() { return H5T_STD_U8LE; }
    static hid_t memory() { return H5T_NATIVE_UINT8; }
};
template <>
struct H5Types<std::int32_t> {
    static hid_t file() { return H5T_STD_I32LE; }
    static hid_t memory() { return H5T_NATIVE_INT32; }
};
template <>
struct H5Types<std::int64_t> {
    static hid_t file() { return H5T_STD_I64LE; }
    static hid_t memory() { return H5T_NATIVE_INT64; }
};
template <>
struct H5Types<std::uint64_t> {
    static hid_t file() { return H5T_STD_U64LE; }
    static hid_t memory() { return H5T_NATIVE_UINT64; }
};

} // namespace

struct H5TreeWriter::Impl {
    std::filesystem::path path;
    std::string where; ///< the path, for messages
    H5Handle file;

    [[nodiscard]] std::string at(const std::string& object) const {
        return fmt::format("file {}, {}", where, object);
    }

    H5Handle open(const std::string& object) const {
        return {H5Oopen(file.get(), object.c_str(), H5P_DEFAULT), H5Oclose, "object open",
                at(object)};
    }

    void attribute(const std::string& object, const std::string& name, hid_t file_type,
                   hid_t mem_type, const void* value) const {
        const H5Handle obj = open(object);
        const H5Handle space = H5Handle::space(H5Screate(H5S_SCALAR), at(object));
        const std::string w = at(object + " attribute " + name);
        const H5Handle attr = H5Handle::attribute(
            H5Acreate2(obj.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
            w);
        h5_check(H5Awrite(attr.get(), mem_type, value), "attribute write", w);
    }

    void dataset(const std::string& path_in_file, const std::vector<std::size_t>& dims,
                 hid_t file_type, hid_t mem_type, const void* data, std::size_t count) const {
        std::size_t n = 1;
        std::vector<hsize_t> d;
        for (const std::size_t x : dims) {
            n *= x;
            d.push_back(x);
        }
        if (n != count) {
            throw InternalError(fmt::format("H5TreeWriter: dataset {} of shape product {} given {} "
                                            "values",
                                            path_in_file, n, count));
        }
        const std::string w = at("dataset " + path_in_file);
        const H5Handle space =
            H5Handle::space(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), w);
        const H5Handle set =
            H5Handle::dataset(H5Dcreate2(file.get(), path_in_file.c_str(), file_type, space.get(),
                                         H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                              w);
        if (count > 0) {
            h5_check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                     "dataset write", w);
        }
    }
};

H5TreeWriter::H5TreeWriter(std::filesystem::path path) : m_impl(std::make_unique<Impl>()) {
    h5_quiet_errors();
    m_impl->path = std::move(path);
    m_impl->where = m_impl->path.string();
    const H5Handle fapl = H5Handle::plist(H5Pcreate(H5P_FILE_ACCESS), m_impl->where);
    h5_check(H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, 0), "core driver", m_impl->where);
    m_impl->file = H5Handle::file(
        H5Fcreate(m_impl->path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), m_impl->where);
}

H5TreeWriter::~H5TreeWriter() = default;

void H5TreeWriter::group(const std::string& path) {
    H5Handle::group(
        H5Gcreate2(m_impl->file.get(), path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        m_impl->at("group " + path));
}

void H5TreeWriter::attribute(const std::string& object, const std::string& name,
                             const std::string& value) {
    const std::string w = m_impl->at(object + " attribute " + name);
    const H5Handle type = H5Handle::type(H5Tcopy(H5T_C_S1), w);
    h5_check(H5Tset_size(type.get(), std::max<std::size_t>(1, value.size())), "string size", w);
    h5_check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "string padding", w);
    const std::string padded = value.empty() ? std::string(1, '\0') : value;
    m_impl->attribute(object, name, type.get(), type.get(), padded.data());
}

template <typename T>
void H5TreeWriter::attribute(const std::string& object, const std::string& name, T value) {
    m_impl->attribute(object, name, H5Types<T>::file(), H5Types<T>::memory(), &value);
}

template <typename T>
void H5TreeWriter::dataset(const std::string& path, const std::vector<std::size_t>& dims,
                           const std::vector<T>& data) {
    m_impl->dataset(path, dims, H5Types<T>::file(), H5Types<T>::memory(), data.data(), data.size());
}

template void H5TreeWriter::attribute<double>(const std::string&, const std::string&, double);
template void H5TreeWriter::attribute<std::uint8_t>(const std::string&, const std::string&,
                                                    std::uint8_t);
template void H5TreeWriter::attribute<std::int32_t>(const std::string&, const std::string&,
                                                    std::int32_t);
template void H5TreeWriter::attribute<std::int64_t>(const std::string&, const std::string&,
                                                    std::int64_t);
template void H5TreeWriter::attribute<std::uint64_t>(const std::string&, const std::string&,
                                                     std::uint64_t);
template void H5TreeWriter::dataset<double>(const std::string&, const std::vector<std::size_t>&,
                                            const std::vector<double>&);
template void H5TreeWriter::dataset<std::uint64_t>(const std::string&,
                                                   const std::vector<std::size_t>&,
                                                   const std::vector<std::uint64_t>&);

void H5TreeWriter::strings(const std::string& path, const std::vector<std::string>& values) {
    std::size_t width = 1;
    for (const auto& v : values) {
        width = std::max(width, v.size());
    }
    std::vector<char> data(values.size() * width, '\0');
    for (std::size_t k = 0; k < values.size(); ++k) {
        std::copy(values[k].begin(), values[k].end(),
                  data.begin() + static_cast<std::ptrdiff_t>(k * width));
    }
    const std::string w = m_impl->at("dataset " + path);
    const H5Handle type = H5Handle::type(H5Tcopy(H5T_C_S1), w);
    h5_check(H5Tset_size(type.get(), width), "string size", w);
    h5_check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "string padding", w);
    m_impl->dataset(path, {values.size()}, type.get(), type.get(), data.data(), values.size());
}

void H5TreeWriter::save() {
    const hid_t f = m_impl->file.get();
    const std::string& where = m_impl->where;
    h5_check(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush", where);
    const ssize_t size = H5Fget_file_image(f, nullptr, 0);
    h5_check(size < 0 ? -1 : 0, "file image", where);
    std::vector<char> image(static_cast<std::size_t>(size));
    h5_check(H5Fget_file_image(f, image.data(), image.size()) < 0 ? -1 : 0, "file image", where);
    std::FILE* out = std::fopen(m_impl->path.c_str(), "wb");
    if (out == nullptr) {
        throw IoError(
            fmt::format("cannot create HDF5 output file {}: {}", where, std::strerror(errno)));
    }
    const bool wrote = std::fwrite(image.data(), 1, image.size(), out) == image.size();
    const int err = errno;
    const bool closed = std::fclose(out) == 0;
    if (!wrote || !closed) {
        throw IoError(fmt::format("cannot write HDF5 output file {} ({} bytes): {}", where,
                                  image.size(), std::strerror(wrote ? errno : err)));
    }
}

} // namespace drumbeat::schema
