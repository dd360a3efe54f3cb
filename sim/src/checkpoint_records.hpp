#pragma once
// The contact records of a checkpoint (simulation_checkpoint.hpp): each pair record as one row of
// 30 f8 values, each particle's three wall records as one row of 99, field by field, so that a
// checkpoint does not depend on the records' layout in memory.
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/sim/contact_store.hpp"

#include <array>
#include <span>
#include <string>
#include <vector>

namespace drumbeat::sim {

void put_pair_records(schema::Checkpoint& cp, const std::string& name,
                      const std::vector<TrackedContact>& records);
[[nodiscard]] std::vector<TrackedContact> get_pair_records(const schema::Checkpoint& cp,
                                                           const std::string& name);
/// The rows of the pair records `name` (SchemaMismatch when absent or not of 30 columns).
[[nodiscard]] std::size_t pair_record_rows(const schema::Checkpoint& cp, const std::string& name);
/// The records at the given rows of `name`, in that order (SchemaMismatch for a row beyond it).
[[nodiscard]] std::vector<TrackedContact> get_pair_records(const schema::Checkpoint& cp,
                                                           const std::string& name,
                                                           std::span<const std::uint32_t> rows);
/// Every particle's three records, a zero record for a wall without an open contact.
void put_wall_records(schema::Checkpoint& cp, const std::string& name,
                      const WallContactStore& walls);
/// The rows of the wall records `name` (SchemaMismatch when absent or not of 99 columns).
[[nodiscard]] std::size_t wall_record_rows(const schema::Checkpoint& cp, const std::string& name);
/// `out` reset to active.size() particles, holding the records of the walls `active` marks
/// (rows checked by wall_record_rows first).
void get_wall_records(const schema::Checkpoint& cp, const std::string& name,
                      std::span<const std::uint8_t> active, WallContactStore& out);

} // namespace drumbeat::sim
