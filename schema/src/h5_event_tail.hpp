#pragma once
/// @file h5_event_tail.hpp
/// The event tail of a compressed run file written live (docs/HDF5_LAYOUT.md "Compressed files
/// written live"): group /events_tail with one dataset per event column, named as in /events,
/// uncompressed and contiguous, `chunk_rows` rows each, its storage allocated when it is
/// created. A flush writes the rows after the last whole chunk into it, in place (its address
/// never changes), so the compressed columns only ever receive whole chunks, each once. A clean
/// close writes those rows into the compressed columns as their last chunk and removes the group.
///
/// Readers take rows [0, E) of a column from /events (E = the shortest event column) and rows
/// [E, event_count) from rows [0, event_count − E) of /events_tail.
#include "h5_column.hpp"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace drumbeat::schema {

class H5EventTail {
public:
    /// One event column: its name, file type and row shape.
    struct Spec {
        const char* name;
        hid_t (*file_type)();
        std::vector<hsize_t> shape;
    };
    /// The event columns in a fixed order; the last is /events/ids.
    static constexpr std::size_t kColumns = 10;
    static constexpr std::size_t kIdsColumn = kColumns - 1;
    static const std::array<Spec, kColumns>& specs();

    H5EventTail() = default;
    /// Creates /events_tail in `file` with `rows` rows per column (ids only with `ids`).
    static H5EventTail create(hid_t file, hsize_t rows, bool ids, const std::string& path);
    /// Opens /events_tail and the columns it holds.
    static H5EventTail open(hid_t file, const std::string& path);
    /// Whether `file` has /events_tail.
    static bool exists(hid_t file, const std::string& path);
    /// Removes /events_tail from `file` (close the tail first).
    static void remove(hid_t file, const std::string& path);

    /// Adds the ids column (a run whose first batch carried ids).
    void add_ids(const std::string& path);
    [[nodiscard]] bool valid() const noexcept { return m_group.valid(); }
    /// Column k of specs(); not valid() when the file has none (ids).
    [[nodiscard]] H5Column& column(std::size_t k) { return m_columns.at(k); }
    /// Closes every column and the group.
    void close();

private:
    H5Handle m_group;
    std::array<H5Column, kColumns> m_columns;
    hsize_t m_rows = 0;
};

} // namespace drumbeat::schema
