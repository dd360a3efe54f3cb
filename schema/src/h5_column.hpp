#pragma once
/// @file h5_column.hpp
/// One extendible, chunked HDF5 dataset seen as a column of rows: dims {rows, shape...} with the
/// first dimension unlimited, chunked along rows ({chunk_rows, shape...}), the filters of a
/// schema::Compression (none by default), no fill (H5D_FILL_TIME_NEVER) and a zero-byte chunk
/// cache, so that whole-chunk writes and reads go straight to the file without a copy through
/// the cache. A compressed column opened for reading gets a cache of two chunks instead, so that
/// reads of parts of a chunk decompress it once.
///
/// Examples: /events/time {n} f8, /events/position {n, 3} f4, /frames/position {frames, N, 3}.
#include "drumbeat/schema/compression.hpp"
#include "h5_handle.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace drumbeat::schema {

class H5Column {
public:
    H5Column() = default;

    /// Creates an empty column `name` under `parent` with file type `type` (e.g.
    /// H5T_IEEE_F32LE), row shape `shape` ({} for scalars per row) and `chunk_rows` rows per
    /// chunk, compressed with `compression`. `file` is the file path, used in error messages.
    static H5Column create(hid_t parent, const std::string& parent_path, const std::string& name,
                           hid_t type, std::vector<hsize_t> shape, hsize_t chunk_rows,
                           const std::string& file, Compression compression = Compression::none);
    /// Creates a column of exactly `rows` rows, uncompressed and contiguous, its storage
    /// allocated at once (H5D_ALLOC_TIME_EARLY): every later write lands in place, at an address
    /// fixed when it was created. For the event tail (docs/HDF5_LAYOUT.md).
    static H5Column create_fixed(hid_t parent, const std::string& parent_path,
                                 const std::string& name, hid_t type, std::vector<hsize_t> shape,
                                 hsize_t rows, const std::string& file);
    /// Opens an existing column; throws SchemaMismatch unless its rank and row shape are `shape`
    /// (an entry 0 in `shape` accepts any extent in that dimension). `for_reading`: a compressed
    /// column gets a chunk cache of two chunks (the writer keeps the zero-byte cache).
    static H5Column open(hid_t parent, const std::string& parent_path, const std::string& name,
                         std::vector<hsize_t> shape, const std::string& file,
                         bool for_reading = false);

    [[nodiscard]] hsize_t rows() const noexcept { return m_rows; }
    /// Values per row (the product of the row shape).
    [[nodiscard]] hsize_t row_values() const noexcept;
    [[nodiscard]] const std::vector<hsize_t>& shape() const noexcept { return m_shape; }
    [[nodiscard]] hid_t id() const noexcept { return m_dataset.get(); }
    [[nodiscard]] bool valid() const noexcept { return m_dataset.valid(); }
    /// "file F, dataset /events/time", for messages.
    [[nodiscard]] const std::string& where() const noexcept { return m_where; }
    /// Whether the column is stored through filters (compressed).
    [[nodiscard]] bool filtered() const noexcept { return m_filtered; }
    /// Rows per chunk.
    [[nodiscard]] hsize_t chunk_rows() const noexcept { return m_chunk_rows; }

    /// Writes `count` rows at `row0` from `data` (in memory type `mem_type`), extending the
    /// dataset when row0 + count > rows().
    void write(hsize_t row0, hsize_t count, hid_t mem_type, const void* data);
    /// Reads `count` rows at `row0` into `data`; throws IoError past the end.
    void read(hsize_t row0, hsize_t count, hid_t mem_type, void* data) const;
    /// Cuts the dataset back to `rows` rows (H5Dset_extent); no-op when it holds no more.
    void truncate(hsize_t rows);
    /// Creates the chunk index of an empty column now (it is otherwise created by the first
    /// write, inside the writer's first flush): writes one zero row and cuts the column back to
    /// none. The index stays, empty, and the freed chunk's space is returned to the file. For a
    /// writer's create() (docs/HDF5_LAYOUT.md "How the writer keeps it").
    void allocate_index();
    /// The same, safe to call from several threads at once (a dataspace of its own per call).
    void read_shared(hsize_t row0, hsize_t count, hid_t mem_type, void* data) const;

    /// Reads only: the column's rows become its first `base` rows (at most its extent) followed
    /// by the first `tail_rows` rows of `tail` (the event tail of a compressed file written live:
    /// docs/HDF5_LAYOUT.md "Compressed files written live"); read() and read_shared() take rows
    /// at or after `base` from `tail`. Not for a column that is written.
    void attach_tail(H5Column tail, hsize_t base, hsize_t tail_rows);
    /// Rows taken from the column's own dataset: rows() without a tail.
    [[nodiscard]] hsize_t stored_rows() const noexcept { return m_tail ? m_base : m_rows; }
    /// Forgets the tail: rows() is the dataset's extent again.
    void detach_tail();

private:
    using Read = void (H5Column::*)(hsize_t, hsize_t, hid_t, void*) const;
    /// What read() and read_shared() share: true when the rows are handled here (none asked
    /// for; or some from the tail: those before it through `reader`, the rest through the tail's
    /// `reader`); IoError past the end; false when they are all in the column's own dataset.
    [[nodiscard]] bool read_edges(hsize_t row0, hsize_t count, hid_t mem_type, void* data,
                                  Read reader) const;
    /// The file dataspace of the current extent, reused by every read and write (its selection
    /// is reset by each call): saves an H5Dget_space per call on small batches.
    [[nodiscard]] hid_t file_space() const;
    /// Selects rows [row0, row0 + count) in the file space; returns the matching memory space.
    [[nodiscard]] H5Handle select_rows(hsize_t row0, hsize_t count) const;

    /// Bytes of one row in memory type `mem_type`.
    [[nodiscard]] std::size_t row_bytes(hid_t mem_type) const;

    H5Handle m_dataset;
    std::unique_ptr<H5Column> m_tail; // attach_tail
    hsize_t m_base = 0;               // rows of m_dataset read before the tail
    hsize_t m_extent = 0;             // the dataset's own extent while a tail is attached
    mutable H5Handle m_space;
    std::vector<hsize_t> m_shape;
    hsize_t m_rows = 0;
    hsize_t m_chunk_rows = 1;
    bool m_filtered = false;
    std::string m_where;
};

} // namespace drumbeat::schema
