#pragma once
/// @file h5_chunk_reader.hpp
/// Reads rows of one event column chunk by chunk, decoding outside HDF5's library lock, so that
/// several threads read one file in parallel (the replay's reading threads).
///
/// HDF5 (thread-safe build) runs every call under one global lock: through H5Dread, the
/// decompression of a chunk blocks every other thread's read. Here only H5Dread_chunk (the
/// stored bytes of one chunk) runs under the lock; the bytes are decoded by the calling thread:
///   * unfiltered columns: the stored bytes are the rows (a whole chunk is read straight into the
///     destination);
///   * columns whose only filter is LZ4 (id 32004, the HDF Group plugin): the chunk is the
///     plugin's frame — original size (8 bytes, big-endian), block size (4 bytes, big-endian),
///     then per block its stored size (4 bytes, big-endian) and the block, stored raw when that
///     size equals the block's decoded size, else LZ4-compressed — decoded with liblz4;
///   * anything else (other filters, a file type other than the memory type): H5Dread.
/// The result is byte for byte what H5Dread gives (tests/schema/test_h5_chunk_reader.cpp).
#include "drumbeat/schema/run_file_reader.hpp"
#include "h5_column.hpp"

#include <cstddef>
#include <vector>

namespace drumbeat::schema {

/// Per-thread buffers of ChunkReader::read (reused between calls).
using ChunkBuffers = ColumnReadBuffers;

class ChunkReader {
public:
    enum class Mode : unsigned char { raw, lz4, h5dread };

    ChunkReader() = default;
    /// For `column` read as `mem_type` (e.g. H5T_NATIVE_FLOAT). The column must outlive it.
    ChunkReader(const H5Column& column, hid_t mem_type);

    [[nodiscard]] Mode mode() const noexcept { return m_mode; }
    /// Reads rows [row0, row0 + count) into `out` (row_bytes() per row). Thread-safe.
    /// Throws IoError past the end or for a missing chunk, SchemaMismatch for a corrupt one.
    void read(hsize_t row0, hsize_t count, void* out, ChunkBuffers& buffers) const;
    [[nodiscard]] std::size_t row_bytes() const noexcept { return m_row_bytes; }

private:
    /// Decodes the stored chunk `src` (`size` bytes) into `dst` (one whole chunk); throws
    /// SchemaMismatch when the bytes do not decode to exactly one chunk.
    void decode(const unsigned char* src, std::size_t size, unsigned filter_mask,
                unsigned char* dst, hsize_t chunk_row) const;

    const H5Column* m_column = nullptr;
    hid_t m_mem_type = -1;
    Mode m_mode = Mode::h5dread;
    std::size_t m_row_bytes = 0;
    std::size_t m_chunk_bytes = 0;
    int m_rank = 1;
};

} // namespace drumbeat::schema
