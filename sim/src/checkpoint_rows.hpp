#pragma once
// A checkpoint's per-row arrays read whole or at selected rows (simulation_checkpoint.hpp): a
// rank of a decomposed run restores the rows of its region alone (DomainHooks::restore_region).
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/vec3.hpp"

#include <cstdint>
#include <fmt/format.h>
#include <span>
#include <string>
#include <vector>

namespace drumbeat::sim {

/// The array `name` of n rows of three f8 (SchemaMismatch otherwise) as vectors: every row, or
/// those of `rows` (ascending row numbers below n) when it is not empty.
inline std::vector<Vec3> get_vec3(const schema::Checkpoint& cp, const std::string& name,
                                  std::size_t n, std::span<const std::uint32_t> rows = {}) {
    const auto d = cp.get<double>(name, 3);
    if (d.size() != 3 * n) {
        throw SchemaMismatch(fmt::format("checkpoint array {}: {} rows where {} are expected", name,
                                         d.size() / 3, n));
    }
    const std::size_t kept = rows.empty() ? n : rows.size();
    std::vector<Vec3> out(kept);
    for (std::size_t k = 0; k < kept; ++k) {
        const std::size_t i = rows.empty() ? k : rows[k];
        out[k] = Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
    }
    return out;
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

/// The array `name` of n rows of one value (SchemaMismatch otherwise), at `rows` or whole.
template <class T>
std::vector<T> get_rows(const schema::Checkpoint& cp, const std::string& name, std::size_t n,
                        std::span<const std::uint32_t> rows = {}) {
    auto v = cp.get<T>(name);
    if (v.size() != n) {
        throw SchemaMismatch(
            fmt::format("checkpoint array {}: {} rows where {} are expected", name, v.size(), n));
    }
    return pick_rows(std::move(v), rows);
}

} // namespace drumbeat::sim
