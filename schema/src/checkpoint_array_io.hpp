#pragma once
// The arrays of a checkpoint slot in HDF5 (run_file_checkpoint.hpp; docs/HDF5_LAYOUT.md
// "Checkpoints"): each a 2-D chunked dataset of its type. A sparse array (checkpoint.hpp) is
// written whole, its zero rows filled in block by block, and an array can be read back sparse,
// only the rows another array of the slot marks, so that neither direction holds the zeros.
#include "drumbeat/schema/checkpoint.hpp"
#include "h5_handle.hpp"

#include <string>

namespace drumbeat::schema {

/// Writes `a` into the group `slot`, reusing a dataset of the same type and columns in place.
void h5_write_checkpoint_array(hid_t slot, const CheckpointArray& a, const std::string& where);

/// The dataset `name` of `slot`; `mask` (not null, dense, of as many rows): sparse, the rows
/// where a value of mask is not zero; otherwise whole.
[[nodiscard]] CheckpointArray h5_read_checkpoint_array(hid_t slot, const std::string& name,
                                                       const std::string& where,
                                                       const CheckpointArray* mask = nullptr);

/// The shape of the dataset `name` of `slot` (SchemaMismatch as h5_read_checkpoint_array).
[[nodiscard]] DeferredArray h5_checkpoint_array_shape(hid_t slot, const std::string& name,
                                                      const std::string& where);

} // namespace drumbeat::schema
