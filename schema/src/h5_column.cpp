#include "h5_column.hpp"

#include "drumbeat/schema/error.hpp"
#include "h5_filters.hpp"
#include "h5_io.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace drumbeat::schema {

namespace {

std::string where_of(const std::string& file, const std::string& parent_path,
                     const std::string& name) {
    return fmt::format("file {}, dataset {}/{}", file, parent_path == "/" ? "" : parent_path, name);
}

H5Handle no_cache_access(const std::string& where, std::size_t bytes = 0) {
    H5Handle dapl = H5Handle::plist(H5Pcreate(H5P_DATASET_ACCESS), where);
    h5_check(H5Pset_chunk_cache(dapl.get(), H5D_CHUNK_CACHE_NSLOTS_DEFAULT, bytes,
                                bytes == 0 ? H5D_CHUNK_CACHE_W0_DEFAULT : 1.0),
             "H5Pset_chunk_cache", where);
    return dapl;
}

} // namespace

H5Column H5Column::create(hid_t parent, const std::string& parent_path, const std::string& name,
                          hid_t type, std::vector<hsize_t> shape, hsize_t chunk_rows,
                          const std::string& file, Compression compression) {
    H5Column column;
    column.m_where = where_of(file, parent_path, name);
    column.m_shape = std::move(shape);
    std::vector<hsize_t> dims{0};
    std::vector<hsize_t> max_dims{H5S_UNLIMITED};
    std::vector<hsize_t> chunk{chunk_rows < 1 ? 1 : chunk_rows};
    for (const hsize_t extent : column.m_shape) {
        dims.push_back(extent);
        // A zero extent (no particles yet) cannot be chunked; let it grow instead.
        max_dims.push_back(extent == 0 ? H5S_UNLIMITED : extent);
        chunk.push_back(extent == 0 ? 1 : extent);
    }
    const auto rank = static_cast<int>(dims.size());
    const H5Handle space =
        H5Handle::space(H5Screate_simple(rank, dims.data(), max_dims.data()), column.m_where);
    const H5Handle dcpl = H5Handle::plist(H5Pcreate(H5P_DATASET_CREATE), column.m_where);
    h5_check(H5Pset_chunk(dcpl.get(), rank, chunk.data()), "H5Pset_chunk", column.m_where);
    h5_check(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), "H5Pset_fill_time", column.m_where);
    h5_set_filters(dcpl.get(), compression, column.m_where);
    column.m_filtered = compression != Compression::none;
    column.m_chunk_rows = chunk[0];
    const H5Handle dapl = no_cache_access(column.m_where);
    column.m_dataset = H5Handle::dataset(
        H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), dapl.get()),
        column.m_where);
    return column;
}

H5Column H5Column::create_fixed(hid_t parent, const std::string& parent_path,
                                const std::string& name, hid_t type, std::vector<hsize_t> shape,
                                hsize_t rows, const std::string& file) {
    H5Column column;
    column.m_where = where_of(file, parent_path, name);
    column.m_shape = std::move(shape);
    std::vector<hsize_t> dims{rows < 1 ? 1 : rows};
    dims.insert(dims.end(), column.m_shape.begin(), column.m_shape.end());
    const auto rank = static_cast<int>(dims.size());
    const H5Handle space =
        H5Handle::space(H5Screate_simple(rank, dims.data(), nullptr), column.m_where);
    const H5Handle dcpl = H5Handle::plist(H5Pcreate(H5P_DATASET_CREATE), column.m_where);
    h5_check(H5Pset_layout(dcpl.get(), H5D_CONTIGUOUS), "H5Pset_layout", column.m_where);
    h5_check(H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY), "H5Pset_alloc_time",
             column.m_where);
    h5_check(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), "H5Pset_fill_time", column.m_where);
    column.m_chunk_rows = dims[0];
    column.m_rows = dims[0];
    column.m_dataset = H5Handle::dataset(
        H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
        column.m_where);
    return column;
}

H5Column H5Column::open(hid_t parent, const std::string& parent_path, const std::string& name,
                        std::vector<hsize_t> shape, const std::string& file, bool for_reading) {
    H5Column column;
    column.m_where = where_of(file, parent_path, name);
    if (!h5_has_link(parent, name.c_str(), column.m_where)) {
        // HDF5 says only "object 'position' doesn't exist", after "dataset open/create failed".
        throw SchemaMismatch(fmt::format("file {}, {}: dataset '{}' is missing; allowed: the "
                                         "layout of docs/HDF5_LAYOUT.md (the file is corrupt or "
                                         "not a drumbeat run file)",
                                         file, parent_path, name));
    }
    const H5Handle dapl = no_cache_access(column.m_where);
    column.m_dataset =
        H5Handle::dataset(H5Dopen2(parent, name.c_str(), dapl.get()), column.m_where);
    {
        const H5Handle dcpl = H5Handle::plist(H5Dget_create_plist(column.id()), column.m_where);
        column.m_filtered =
            h5_check(H5Pget_nfilters(dcpl.get()), "H5Pget_nfilters", column.m_where) > 0;
        if (H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {
            std::vector<hsize_t> chunk(static_cast<std::size_t>(shape.size()) + 1, 1);
            h5_check(H5Pget_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
                     "H5Pget_chunk", column.m_where);
            column.m_chunk_rows = chunk[0];
        }
    }
    if (for_reading && column.m_filtered) {
        // Reopened with a cache of two chunks: a read of part of a chunk decompresses it once.
        const H5Handle type = H5Handle::type(H5Dget_type(column.id()), column.m_where);
        const H5Handle space = H5Handle::space(H5Dget_space(column.id()), column.m_where);
        const int rank = H5Sget_simple_extent_ndims(space.get());
        std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 1)), 0);
        H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
        std::size_t chunk_bytes = H5Tget_size(type.get()) * column.m_chunk_rows;
        for (std::size_t d = 1; d < dims.size(); ++d) {
            chunk_bytes *= std::max<hsize_t>(dims[d], 1);
        }
        column.m_dataset = H5Handle();
        const H5Handle cached = no_cache_access(column.m_where, 2 * chunk_bytes);
        column.m_dataset =
            H5Handle::dataset(H5Dopen2(parent, name.c_str(), cached.get()), column.m_where);
    }
    const H5Handle space = H5Handle::space(H5Dget_space(column.id()), column.m_where);
    const int rank = h5_check(H5Sget_simple_extent_ndims(space.get()), "H5Sget_simple_extent_ndims",
                              column.m_where);
    if (rank != static_cast<int>(shape.size()) + 1) {
        throw SchemaMismatch(fmt::format("{}: rank {} where schema v1 has rank {}", column.m_where,
                                         rank, shape.size() + 1));
    }
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    h5_check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr),
             "H5Sget_simple_extent_dims", column.m_where);
    for (std::size_t d = 0; d < shape.size(); ++d) {
        if (shape[d] != 0 && dims[d + 1] != shape[d]) {
            throw SchemaMismatch(fmt::format("{}: dimension {} is {} where {} is expected",
                                             column.m_where, d + 1, dims[d + 1], shape[d]));
        }
        shape[d] = dims[d + 1];
    }
    column.m_shape = std::move(shape);
    column.m_rows = dims[0];
    return column;
}

hid_t H5Column::file_space() const {
    if (!m_space.valid()) {
        m_space = H5Handle::space(H5Dget_space(id()), m_where);
    }
    return m_space.get();
}

hsize_t H5Column::row_values() const noexcept {
    hsize_t n = 1;
    for (const hsize_t extent : m_shape) {
        n *= extent;
    }
    return n;
}

H5Handle H5Column::select_rows(hsize_t row0, hsize_t count) const {
    std::vector<hsize_t> start(m_shape.size() + 1, 0);
    std::vector<hsize_t> extent{count};
    extent.insert(extent.end(), m_shape.begin(), m_shape.end());
    start[0] = row0;
    h5_check(H5Sselect_hyperslab(file_space(), H5S_SELECT_SET, start.data(), nullptr, extent.data(),
                                 nullptr),
             "H5Sselect_hyperslab", m_where);
    return H5Handle::space(
        H5Screate_simple(static_cast<int>(extent.size()), extent.data(), nullptr), m_where);
}

void H5Column::write(hsize_t row0, hsize_t count, hid_t mem_type, const void* data) {
    if (count == 0) {
        return;
    }
    if (row0 + count > m_rows) {
        std::vector<hsize_t> dims{row0 + count};
        dims.insert(dims.end(), m_shape.begin(), m_shape.end());
        h5_check(H5Dset_extent(id(), dims.data()), "H5Dset_extent", m_where);
        m_rows = row0 + count;
        m_space.reset(); // the extent changed
    }
    const H5Handle mem_space = select_rows(row0, count);
    h5_check(H5Dwrite(id(), mem_type, mem_space.get(), file_space(), H5P_DEFAULT, data), "H5Dwrite",
             m_where);
}

std::size_t H5Column::row_bytes(hid_t mem_type) const {
    return H5Tget_size(mem_type) * static_cast<std::size_t>(row_values());
}

void H5Column::attach_tail(H5Column tail, hsize_t base, hsize_t tail_rows) {
    if (base > m_rows || tail_rows > tail.rows()) {
        throw SchemaMismatch(fmt::format("{}: tail of {} rows after row {} where the dataset "
                                         "holds {} rows and the tail {}",
                                         m_where, tail_rows, base, m_rows, tail.rows()));
    }
    m_extent = m_rows;
    m_base = base;
    m_rows = base + tail_rows;
    m_tail = std::make_unique<H5Column>(std::move(tail));
}

void H5Column::detach_tail() {
    if (m_tail) {
        m_rows = m_extent;
        m_tail.reset();
    }
}

bool H5Column::read_edges(hsize_t row0, hsize_t count, hid_t mem_type, void* data,
                          Read reader) const {
    if (count == 0) {
        return true;
    }
    if (row0 + count > m_rows) {
        throw IoError(fmt::format("{}: rows [{}, {}) requested but the dataset holds {} rows",
                                  m_where, row0, row0 + count, m_rows));
    }
    if (m_tail && row0 + count > m_base) {
        const hsize_t head = row0 < m_base ? m_base - row0 : 0;
        if (head > 0) {
            (this->*reader)(row0, head, mem_type, data);
        }
        ((*m_tail).*reader)(row0 + head - m_base, count - head, mem_type,
                            static_cast<char*>(data) + head * row_bytes(mem_type));
        return true;
    }
    return false;
}

void H5Column::read(hsize_t row0, hsize_t count, hid_t mem_type, void* data) const {
    if (read_edges(row0, count, mem_type, data, &H5Column::read)) {
        return;
    }
    const H5Handle mem_space = select_rows(row0, count);
    h5_check(H5Dread(id(), mem_type, mem_space.get(), file_space(), H5P_DEFAULT, data), "H5Dread",
             m_where);
}

void H5Column::truncate(hsize_t rows) {
    if (rows >= m_rows) {
        return;
    }
    std::vector<hsize_t> dims{rows};
    dims.insert(dims.end(), m_shape.begin(), m_shape.end());
    h5_check(H5Dset_extent(id(), dims.data()), "H5Dset_extent", m_where);
    m_rows = rows;
    m_space.reset();
}

void H5Column::allocate_index() {
    if (m_rows != 0) {
        throw InternalError(m_where + ": allocate_index on a column that holds rows");
    }
    if (row_values() == 0) {
        return; // a row of no values (a frame of no particles) allocates no chunk
    }
    const H5Handle type(H5Dget_type(id()), H5Tclose, "H5Dget_type", m_where);
    const std::vector<std::uint8_t> zero(H5Tget_size(type.get()) * row_values(), 0);
    write(0, 1, type.get(), zero.data());
    truncate(0);
}

void H5Column::read_shared(hsize_t row0, hsize_t count, hid_t mem_type, void* data) const {
    if (read_edges(row0, count, mem_type, data, &H5Column::read_shared)) {
        return;
    }
    const H5Handle space = H5Handle::space(H5Dget_space(id()), m_where);
    std::vector<hsize_t> start(m_shape.size() + 1, 0);
    std::vector<hsize_t> extent{count};
    extent.insert(extent.end(), m_shape.begin(), m_shape.end());
    start[0] = row0;
    h5_check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, extent.data(),
                                 nullptr),
             "H5Sselect_hyperslab", m_where);
    const H5Handle mem_space = H5Handle::space(
        H5Screate_simple(static_cast<int>(extent.size()), extent.data(), nullptr), m_where);
    h5_check(H5Dread(id(), mem_type, mem_space.get(), space.get(), H5P_DEFAULT, data), "H5Dread",
             m_where);
}

} // namespace drumbeat::schema
