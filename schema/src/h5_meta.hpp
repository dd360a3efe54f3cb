#pragma once
/// @file h5_meta.hpp
/// Writing and reading /meta and /particles of a run file (layout: docs/HDF5_LAYOUT.md).
#include "drumbeat/schema/run_meta.hpp"
#include "h5_handle.hpp"

#include <string>

namespace drumbeat::schema {

/// Creates /meta (attributes, scene, pairs, species) and /particles in `file`. The written
/// schema_version is kSchemaVersion whatever meta.schema_version says; an empty
/// software_version is written as kSoftwareVersion. Throws SchemaMismatch if the particle
/// table's columns differ in length.
void h5_write_meta(hid_t file, const RunMeta& meta, const std::string& path);

/// Checks /meta's schema_version (SchemaMismatch naming the file and both versions) and reads
/// the whole RunMeta back.
RunMeta h5_read_meta(hid_t file, const std::string& path);

} // namespace drumbeat::schema
