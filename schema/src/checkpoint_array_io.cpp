// The arrays of a checkpoint slot in HDF5 (checkpoint_array_io.hpp): types, whole and sparse
// writes and reads.
#include "checkpoint_array_io.hpp"

#include "drumbeat/schema/error.hpp"
#include "h5_io.hpp"

#include <algorithm>
#include <cstring>
#include <fmt/format.h>
#include <optional>

namespace drumbeat::schema {

namespace {

constexpr hsize_t kChunkBytes = hsize_t{1} << 20;

hid_t file_type(CheckpointType t) {
    switch (t) {
    case CheckpointType::f64:
        return H5T_IEEE_F64LE;
    case CheckpointType::u64:
        return H5T_STD_U64LE;
    case CheckpointType::i64:
        return H5T_STD_I64LE;
    case CheckpointType::u32:
        return H5T_STD_U32LE;
    case CheckpointType::i32:
        return H5T_STD_I32LE;
    case CheckpointType::u8:
        return H5T_STD_U8LE;
    }
    return H5T_STD_U8LE;
}

hid_t memory_type(CheckpointType t) {
    switch (t) {
    case CheckpointType::f64:
        return H5T_NATIVE_DOUBLE;
    case CheckpointType::u64:
        return H5T_NATIVE_UINT64;
    case CheckpointType::i64:
        return H5T_NATIVE_INT64;
    case CheckpointType::u32:
        return H5T_NATIVE_UINT32;
    case CheckpointType::i32:
        return H5T_NATIVE_INT32;
    case CheckpointType::u8:
        return H5T_NATIVE_UINT8;
    }
    return H5T_NATIVE_UINT8;
}

std::optional<CheckpointType> type_of_file(hid_t type) {
    const H5T_class_t c = H5Tget_class(type);
    const std::size_t size = H5Tget_size(type);
    if (c == H5T_FLOAT && size == 8) {
        return CheckpointType::f64;
    }
    if (c != H5T_INTEGER) {
        return std::nullopt;
    }
    const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
    switch (size) {
    case 8:
        return is_signed ? CheckpointType::i64 : CheckpointType::u64;
    case 4:
        return is_signed ? CheckpointType::i32 : CheckpointType::u32;
    case 1:
        return is_signed ? std::nullopt : std::optional(CheckpointType::u8);
    default:
        return std::nullopt;
    }
}

/// Rows [first, first + count) of `dataset` (rows × cols) to or from `buffer`.
void block_io(hid_t dataset, const CheckpointArray& a, hsize_t first, hsize_t count, void* buffer,
              bool write, const std::string& w) {
    const hsize_t cols = std::max<hsize_t>(a.cols, 1);
    const hsize_t start[2] = {first, 0};
    const hsize_t size[2] = {count, cols};
    const H5Handle file_space = H5Handle::space(H5Dget_space(dataset), w);
    h5_check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, size, nullptr),
             "H5Sselect_hyperslab", w);
    const H5Handle memory = H5Handle::space(H5Screate_simple(2, size, nullptr), w);
    if (write) {
        h5_check(H5Dwrite(dataset, memory_type(a.type), memory.get(), file_space.get(), H5P_DEFAULT,
                          buffer),
                 "H5Dwrite", w);
    } else {
        h5_check(H5Dread(dataset, memory_type(a.type), memory.get(), file_space.get(), H5P_DEFAULT,
                         buffer),
                 "H5Dread", w);
    }
}

/// Rows in a block of sparse writing and reading: about one chunk (1 MiB), so that the zeros
/// between the held rows are never all in memory.
hsize_t block_rows(const CheckpointArray& a) {
    return std::max<hsize_t>(1, kChunkBytes / std::max<hsize_t>(1, a.row_bytes()));
}

/// A sparse array written whole, block by block: the held rows among zeros.
void write_sparse(hid_t dataset, const CheckpointArray& a, const std::string& w) {
    const hsize_t rows = a.rows();
    const hsize_t row = a.row_bytes();
    if (a.held.size() * row != a.bytes.size()) {
        throw InternalError(
            fmt::format("{}: {} bytes for {} held rows", w, a.bytes.size(), a.held.size()));
    }
    const hsize_t block = block_rows(a);
    std::vector<std::uint8_t> buffer;
    std::size_t k = 0; // the next held row
    for (hsize_t first = 0; first < rows; first += block) {
        const hsize_t count = std::min(block, rows - first);
        buffer.assign(count * row, 0);
        for (; k < a.held.size() && a.held[k] < first + count; ++k) {
            if (a.held[k] < first) {
                throw InternalError(fmt::format("{}: held rows not ascending", w));
            }
            std::memcpy(buffer.data() + (a.held[k] - first) * row, a.bytes.data() + k * row, row);
        }
        block_io(dataset, a, first, count, buffer.data(), true, w);
    }
    if (k != a.held.size()) {
        throw InternalError(fmt::format("{}: a held row beyond its {} rows", w, rows));
    }
}

/// The rows of `a` (of `rows` in the file) that `mask` marks, block by block.
void read_sparse(hid_t dataset, CheckpointArray& a, hsize_t rows, const CheckpointArray& mask,
                 const std::string& w) {
    a.sparse = true;
    a.total_rows = rows;
    const hsize_t row = a.row_bytes();
    const hsize_t mask_row = mask.row_bytes();
    const auto marked = [&](hsize_t r) {
        const std::uint8_t* m = mask.bytes.data() + r * mask_row;
        return std::any_of(m, m + mask_row, [](std::uint8_t b) { return b != 0; });
    };
    const hsize_t block = block_rows(a);
    std::vector<std::uint8_t> buffer;
    for (hsize_t first = 0; first < rows; first += block) {
        const hsize_t count = std::min(block, rows - first);
        hsize_t wanted = 0;
        for (hsize_t r = first; r < first + count; ++r) {
            wanted += marked(r) ? 1 : 0;
        }
        if (wanted == 0) {
            continue;
        }
        buffer.resize(count * row);
        block_io(dataset, a, first, count, buffer.data(), false, w);
        for (hsize_t r = first; r < first + count; ++r) {
            if (marked(r)) {
                a.held.push_back(r);
                a.bytes.insert(a.bytes.end(),
                               buffer.begin() + static_cast<std::ptrdiff_t>((r - first) * row),
                               buffer.begin() + static_cast<std::ptrdiff_t>((r - first + 1) * row));
            }
        }
    }
}

} // namespace

/// Writes one array into `slot`, reusing a dataset of the same type and columns in place (its
/// chunks are overwritten where they are, so the file does not grow checkpoint by checkpoint).
void h5_write_checkpoint_array(hid_t slot, const CheckpointArray& a, const std::string& where) {
    const std::string w = fmt::format("{}, dataset {}", where, a.name);
    const hsize_t rows = a.rows();
    const hsize_t cols = std::max<hsize_t>(a.cols, 1);
    H5Handle dataset;
    if (h5_has_link(slot, a.name.c_str(), w)) {
        dataset = H5Handle::dataset(H5Dopen2(slot, a.name.c_str(), H5P_DEFAULT), w);
        const H5Handle type = H5Handle::type(H5Dget_type(dataset.get()), w);
        const H5Handle space = H5Handle::space(H5Dget_space(dataset.get()), w);
        hsize_t dims[2] = {0, 0};
        const bool same =
            type_of_file(type.get()) == a.type && H5Sget_simple_extent_ndims(space.get()) == 2 &&
            H5Sget_simple_extent_dims(space.get(), dims, nullptr) == 2 && dims[1] == cols;
        if (!same) {
            dataset.reset();
            h5_check(H5Ldelete(slot, a.name.c_str(), H5P_DEFAULT), "H5Ldelete", w);
        }
    }
    if (!dataset.valid()) {
        const hsize_t dims[2] = {0, cols};
        const hsize_t max_dims[2] = {H5S_UNLIMITED, cols};
        const hsize_t row_bytes = cols * checkpoint_type_size(a.type);
        // At most 1 MiB a chunk, and no more rows than the array has (a one-value array is one
        // 8-byte chunk): every chunk is allocated whole.
        const hsize_t chunk_rows =
            std::clamp<hsize_t>(rows, 1, std::max<hsize_t>(1, kChunkBytes / row_bytes));
        const hsize_t chunk[2] = {chunk_rows, cols};
        const H5Handle space = H5Handle::space(H5Screate_simple(2, dims, max_dims), w);
        const H5Handle dcpl = H5Handle::plist(H5Pcreate(H5P_DATASET_CREATE), w);
        h5_check(H5Pset_chunk(dcpl.get(), 2, chunk), "H5Pset_chunk", w);
        h5_check(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), "H5Pset_fill_time", w);
        dataset = H5Handle::dataset(H5Dcreate2(slot, a.name.c_str(), file_type(a.type), space.get(),
                                               H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                                    w);
    }
    const hsize_t extent[2] = {rows, cols};
    h5_check(H5Dset_extent(dataset.get(), extent), "H5Dset_extent", w);
    if (rows == 0) {
        return;
    }
    if (a.sparse) {
        write_sparse(dataset.get(), a, w);
        return;
    }
    const H5Handle memory = H5Handle::space(H5Screate_simple(2, extent, nullptr), w);
    h5_check(H5Dwrite(dataset.get(), memory_type(a.type), memory.get(), H5S_ALL, H5P_DEFAULT,
                      a.bytes.data()),
             "H5Dwrite", w);
}

namespace {

/// The dataset `name` of `slot`, open, with its shape (a 2-D array of a checkpoint type).
DeferredArray open_array(hid_t slot, const std::string& name, const std::string& w,
                         H5Handle& dataset) {
    dataset = H5Handle::dataset(H5Dopen2(slot, name.c_str(), H5P_DEFAULT), w);
    const H5Handle type = H5Handle::type(H5Dget_type(dataset.get()), w);
    const H5Handle space = H5Handle::space(H5Dget_space(dataset.get()), w);
    const auto t = type_of_file(type.get());
    hsize_t dims[2] = {0, 0};
    if (!t || H5Sget_simple_extent_ndims(space.get()) != 2) {
        throw SchemaMismatch(fmt::format("{}: not a 2-D array of f8, u8, i8, u4, i4 or u1", w));
    }
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    return {name, *t, dims[1], dims[0]};
}

} // namespace

DeferredArray h5_checkpoint_array_shape(hid_t slot, const std::string& name,
                                        const std::string& where) {
    H5Handle dataset;
    return open_array(slot, name, fmt::format("{}, dataset {}", where, name), dataset);
}

CheckpointArray h5_read_checkpoint_array(hid_t slot, const std::string& name,
                                         const std::string& where, const CheckpointArray* mask) {
    const std::string w = fmt::format("{}, dataset {}", where, name);
    H5Handle dataset;
    const DeferredArray shape = open_array(slot, name, w, dataset);
    CheckpointArray a{name, shape.type, shape.cols, {}, false, {}, 0};
    if (mask != nullptr && !mask->sparse && mask->rows() == shape.rows) {
        read_sparse(dataset.get(), a, shape.rows, *mask, w);
        return a;
    }
    a.bytes.resize(shape.rows * shape.cols * checkpoint_type_size(shape.type));
    if (!a.bytes.empty()) {
        h5_check(H5Dread(dataset.get(), memory_type(shape.type), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                         a.bytes.data()),
                 "H5Dread", w);
    }
    return a;
}
} // namespace drumbeat::schema
