#pragma once
/// @file h5_tree_writer.hpp
/// A small HDF5 file of groups, scalar attributes and whole datasets, for results that are not
/// a run file (the analyzer's `--format h5` outputs). Objects are named by absolute path
/// ("/rrte/000/cells"); a parent group must exist before its children.
///
/// The file is built in memory (HDF5's core driver, no backing store) and written out by save()
/// in one piece: HDF5 itself never writes to disk, so a full disk fails save() with IoError
/// naming the path instead of failing an HDF5 close. File types are little-endian: f8 (double),
/// u8 (uint8), i4 (int32), i8 (int64), u8 (uint64); strings are fixed-length, NUL-padded.
///
///   schema::H5TreeWriter out(path);
///   out.attribute("/", "run_id", std::string("c0ffee"));
///   out.group("/rrte");
///   out.dataset<double>("/rrte/energy", {2, 3}, values);
///   out.save();
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace drumbeat::schema {

class H5TreeWriter {
public:
    /// An empty file for `path` (nothing is written before save()). IoError if HDF5 refuses.
    explicit H5TreeWriter(std::filesystem::path path);
    ~H5TreeWriter();
    H5TreeWriter(const H5TreeWriter&) = delete;
    H5TreeWriter& operator=(const H5TreeWriter&) = delete;

    /// Creates the group `path`.
    void group(const std::string& path);
    /// A string attribute `name` on the group or dataset `object`.
    void attribute(const std::string& object, const std::string& name, const std::string& value);
    /// A scalar attribute; T is double, std::uint8_t, std::int32_t, std::int64_t or std::uint64_t.
    template <typename T>
    void attribute(const std::string& object, const std::string& name, T value);
    /// A dataset of shape `dims` (row-major, product = data.size()); T is double or std::uint64_t.
    template <typename T>
    void dataset(const std::string& path, const std::vector<std::size_t>& dims,
                 const std::vector<T>& data);
    /// A 1-D dataset of fixed-length strings (the longest value's length, at least 1).
    void strings(const std::string& path, const std::vector<std::string>& values);

    /// Writes the file's image to the path; IoError naming it on any failure (what was written
    /// stays: the caller removes it).
    void save();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace drumbeat::schema
