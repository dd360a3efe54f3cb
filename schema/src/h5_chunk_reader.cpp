#include "h5_chunk_reader.hpp"

#include "drumbeat/schema/error.hpp"
#include "h5_filters.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <fmt/format.h>
#include <lz4.h>

namespace drumbeat::schema {

namespace {

std::uint64_t big_endian(const unsigned char* p, int bytes) {
    std::uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) {
        v = (v << 8) | p[k];
    }
    return v;
}

constexpr int kMaxRank = 4;

} // namespace

ChunkReader::ChunkReader(const H5Column& column, hid_t mem_type)
    : m_column(&column), m_mem_type(mem_type) {
    const std::string& where = column.where();
    m_rank = static_cast<int>(column.shape().size()) + 1;
    m_row_bytes = H5Tget_size(mem_type) * column.row_values();
    m_chunk_bytes = m_row_bytes * column.chunk_rows();
    const H5Handle dcpl = H5Handle::plist(H5Dget_create_plist(column.id()), where);
    const H5Handle type = H5Handle::type(H5Dget_type(column.id()), where);
    if (m_rank > kMaxRank || H5Pget_layout(dcpl.get()) != H5D_CHUNKED ||
        H5Tequal(type.get(), mem_type) <= 0) {
        return; // H5Dread
    }
    const int filters = h5_check(H5Pget_nfilters(dcpl.get()), "H5Pget_nfilters", where);
    if (filters == 0) {
        m_mode = Mode::raw;
        return;
    }
    if (filters == 1) {
        unsigned flags = 0;
        std::size_t values = 0;
        unsigned config = 0;
        const H5Z_filter_t id =
            H5Pget_filter2(dcpl.get(), 0, &flags, &values, nullptr, 0, nullptr, &config);
        if (id == kFilterLz4) {
            m_mode = Mode::lz4;
        }
    }
}

void ChunkReader::decode(const unsigned char* src, std::size_t size, unsigned filter_mask,
                         unsigned char* dst, hsize_t chunk_row) const {
    const auto corrupt = [&](const char* what) {
        return SchemaMismatch(fmt::format("{}: chunk at row {}: {} (the file is corrupt)",
                                          m_column->where(), chunk_row, what));
    };
    if (m_mode == Mode::raw || (filter_mask & 1u) != 0) { // stored unfiltered
        if (size != m_chunk_bytes) {
            throw corrupt("stored size is not the chunk size");
        }
        std::memcpy(dst, src, size);
        return;
    }
    if (size < 12 || big_endian(src, 8) != m_chunk_bytes) {
        throw corrupt("LZ4 frame header does not give the chunk size");
    }
    const std::size_t block = big_endian(src + 8, 4);
    if (block == 0) {
        throw corrupt("LZ4 block size 0");
    }
    std::size_t in = 12;
    std::size_t out = 0;
    while (out < m_chunk_bytes) {
        const std::size_t want = std::min(block, m_chunk_bytes - out);
        if (in + 4 > size) {
            throw corrupt("LZ4 frame ends early");
        }
        const std::size_t stored = big_endian(src + in, 4);
        in += 4;
        if (stored > size - in) {
            throw corrupt("LZ4 block runs past the chunk");
        }
        if (stored == want) {
            std::memcpy(dst + out, src + in, want);
        } else {
            const int got = LZ4_decompress_safe(reinterpret_cast<const char*>(src + in),
                                                reinterpret_cast<char*>(dst + out),
                                                static_cast<int>(stored), static_cast<int>(want));
            if (got < 0 || static_cast<std::size_t>(got) != want) {
                throw corrupt("LZ4 block does not decode to its size");
            }
        }
        in += stored;
        out += want;
    }
}

void ChunkReader::read(hsize_t row0, hsize_t count, void* out, ChunkBuffers& buffers) const {
    if (count == 0) {
        return;
    }
    const H5Column& c = *m_column;
    if (row0 + count > c.rows()) {
        throw IoError(fmt::format("{}: rows [{}, {}) requested but the dataset holds {} rows",
                                  c.where(), row0, row0 + count, c.rows()));
    }
    auto* dst = static_cast<unsigned char*>(out);
    if (m_mode == Mode::h5dread) {
        c.read_shared(row0, count, m_mem_type, out);
        return;
    }
    if (const hsize_t stored_rows = c.stored_rows(); row0 + count > stored_rows) {
        // Rows of the event tail (an incomplete compressed file): read through the column.
        const hsize_t head = row0 < stored_rows ? stored_rows - row0 : 0;
        read(row0, head, out, buffers);
        c.read_shared(row0 + head, count - head, m_mem_type, dst + head * m_row_bytes);
        return;
    }
    const hsize_t chunk_rows = c.chunk_rows();
    for (hsize_t first = row0 / chunk_rows * chunk_rows; first < row0 + count;
         first += chunk_rows) {
        const hsize_t lo = std::max(row0, first);
        const hsize_t hi = std::min(row0 + count, first + chunk_rows);
        std::array<hsize_t, kMaxRank> offset{};
        offset[0] = first;
        hsize_t stored = 0;
        h5_check(H5Dget_chunk_storage_size(c.id(), offset.data(), &stored),
                 "H5Dget_chunk_storage_size", c.where());
        if (stored == 0) {
            throw IoError(fmt::format("{}: chunk at row {} was never written", c.where(), first));
        }
        unsigned char* target = dst + (lo - row0) * m_row_bytes;
        const bool whole = lo == first && hi == first + chunk_rows;
        uint32_t mask = 0;
        if (m_mode == Mode::raw && whole && stored == m_chunk_bytes) {
            h5_check(H5Dread_chunk(c.id(), H5P_DEFAULT, offset.data(), &mask, target),
                     "H5Dread_chunk", c.where());
            continue;
        }
        buffers.stored.resize(stored);
        h5_check(H5Dread_chunk(c.id(), H5P_DEFAULT, offset.data(), &mask, buffers.stored.data()),
                 "H5Dread_chunk", c.where());
        if (whole) {
            decode(buffers.stored.data(), stored, mask, target, first);
            continue;
        }
        buffers.decoded.resize(m_chunk_bytes);
        decode(buffers.stored.data(), stored, mask, buffers.decoded.data(), first);
        std::memcpy(target, buffers.decoded.data() + (lo - first) * m_row_bytes,
                    (hi - lo) * m_row_bytes);
    }
}

} // namespace drumbeat::schema
