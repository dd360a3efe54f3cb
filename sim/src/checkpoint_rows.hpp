#pragma once
// A checkpoint's per-row arrays read whole or at selected rows (simulation_checkpoint.hpp): a
// rank of a decomposed run restores the rows of its region alone (DomainHooks::restore_region).
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace drumbeat::sim {

/// The rows of a dense checkpoint array read in place (no copy of the array): row k's value,
/// one T of `sizeof(T)` bytes (a row of `cols` values of the array's type), copied out of the
/// bytes (they are not T objects).
template <class T>
class RowView {
public:
    /// The array `name` of type V and `cols` columns (sizeof(T) = cols × sizeof(V)) of n rows
    /// (SchemaMismatch naming it otherwise, or when it is held sparse).
    template <class V>
    static RowView of(const schema::Checkpoint& cp, const std::string& name, std::uint64_t cols,
                      std::size_t n) {
        static_assert(std::is_trivially_copyable_v<T>);
        const schema::CheckpointArray& a = cp.array(name, schema::checkpoint_type_of<V>(), cols);
        if (sizeof(T) != cols * sizeof(V) || a.sparse || a.rows() != n) {
            throw SchemaMismatch(fmt::format("checkpoint array {}: {} rows where {} are expected",
                                             name, a.rows(), n));
        }
        return RowView(a.bytes.data(), n);
    }
    /// The rows `a` holds as they are (a sparse array's held rows, in their order).
    static RowView held(const schema::CheckpointArray& a) {
        static_assert(std::is_trivially_copyable_v<T>);
        return RowView(a.bytes.data(), a.bytes.size() / sizeof(T));
    }
    [[nodiscard]] std::size_t size() const noexcept { return m_rows; }
    [[nodiscard]] T operator[](std::size_t k) const noexcept {
        T out;
        std::memcpy(&out, m_bytes + k * sizeof(T), sizeof(T));
        return out;
    }
    /// Every row, or those of `rows` (ascending row numbers below size()) when it is not empty.
    [[nodiscard]] std::vector<T> pick(std::span<const std::uint32_t> rows = {}) const {
        if (rows.empty()) {
            std::vector<T> out(m_rows);
            if (m_rows > 0) {
                std::memcpy(out.data(), m_bytes, m_rows * sizeof(T));
            }
            return out;
        }
        std::vector<T> out(rows.size());
        for (std::size_t k = 0; k < rows.size(); ++k) {
            out[k] = (*this)[rows[k]];
        }
        return out;
    }

private:
    RowView(const std::uint8_t* bytes, std::size_t rows) : m_bytes(bytes), m_rows(rows) {}
    const std::uint8_t* m_bytes;
    std::size_t m_rows;
};

/// One byte a row of n rows: 1 at `rows`.
inline std::vector<std::uint8_t> row_mask(std::size_t n, std::span<const std::uint32_t> rows) {
    std::vector<std::uint8_t> mask(n, 0);
    for (const std::uint32_t r : rows) {
        mask[r] = 1;
    }
    return mask;
}

/// The rows of the array `name` of `type` and `cols` columns, read or deferred (SchemaMismatch
/// naming it when it is absent or of another shape).
inline std::uint64_t array_rows(const schema::Checkpoint& cp, const std::string& name,
                                schema::CheckpointType type, std::uint64_t cols) {
    const schema::DeferredArray* d = cp.deferred_array(name);
    if (d == nullptr) {
        return cp.array(name, type, cols).rows();
    }
    if (d->type != type || d->cols != cols) {
        throw SchemaMismatch(fmt::format("checkpoint array {}: {} columns of type {} where {} of "
                                         "type {} are expected",
                                         name, d->cols, static_cast<int>(d->type), cols,
                                         static_cast<int>(type)));
    }
    return d->rows;
}

/// A deferred array (Checkpoint::deferred) read from its file: every row, or (`rows` not
/// empty, ascending below its n rows) those alone, held sparse in their order.
inline schema::CheckpointArray read_deferred(const schema::Checkpoint& cp, const std::string& name,
                                             schema::CheckpointType type, std::uint64_t cols,
                                             std::size_t n, std::span<const std::uint32_t> rows) {
    const std::uint64_t have = array_rows(cp, name, type, cols);
    if (have != n) {
        throw SchemaMismatch(
            fmt::format("checkpoint array {}: {} rows where {} are expected", name, have, n));
    }
    if (!cp.read_rows) {
        throw InternalError(
            fmt::format("checkpoint array {} was left in a file it cannot read", name));
    }
    schema::CheckpointArray a =
        cp.read_rows(name, rows.empty() ? std::vector<std::uint8_t>() : row_mask(n, rows));
    const std::size_t want = rows.empty() ? n : rows.size();
    if (a.type != type || a.cols != cols || a.bytes.size() != want * a.row_bytes()) {
        throw SchemaMismatch(
            fmt::format("checkpoint array {}: {} rows read where {} are "
                        "expected",
                        name, a.bytes.size() / std::max<std::uint64_t>(1, a.row_bytes()), want));
    }
    return a;
}

/// A row of three f8 (x, y, z) as a checkpoint holds it.
struct Vec3Row {
    double v[3];
};

/// The array `name` of n rows of three f8 as vectors: every row, or those of `rows` (ascending
/// row numbers below n) when it is not empty (SchemaMismatch when it has other rows).
inline std::vector<Vec3> get_vec3(const schema::Checkpoint& cp, const std::string& name,
                                  std::size_t n, std::span<const std::uint32_t> rows = {}) {
    const std::size_t kept = rows.empty() ? n : rows.size();
    std::vector<Vec3> out(kept);
    if (cp.deferred_array(name) != nullptr) { // read from the file: the rows wanted alone
        const auto a = read_deferred(cp, name, schema::CheckpointType::f64, 3, n, rows);
        const auto view = RowView<Vec3Row>::held(a);
        for (std::size_t k = 0; k < kept; ++k) {
            const Vec3Row r = view[k];
            out[k] = Vec3(r.v[0], r.v[1], r.v[2]);
        }
        return out;
    }
    const auto view = RowView<Vec3Row>::of<double>(cp, name, 3, n);
    for (std::size_t k = 0; k < kept; ++k) {
        const Vec3Row r = view[rows.empty() ? k : rows[k]];
        out[k] = Vec3(r.v[0], r.v[1], r.v[2]);
    }
    return out;
}

/// The array `name` of n rows of one value, at `rows` or whole (SchemaMismatch otherwise).
template <class T>
std::vector<T> get_rows(const schema::Checkpoint& cp, const std::string& name, std::size_t n,
                        std::span<const std::uint32_t> rows = {}) {
    return RowView<T>::template of<T>(cp, name, 1, n).pick(rows);
}

/// `values` at `rows` (ascending), or all of them when `rows` is empty.
template <class T>
std::vector<T> pick_rows(std::vector<T> values, std::span<const std::uint32_t> rows) {
    if (rows.empty()) {
        return values;
    }
    std::vector<T> out(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
        out[k] = values[rows[k]];
    }
    return out;
}

} // namespace drumbeat::sim
