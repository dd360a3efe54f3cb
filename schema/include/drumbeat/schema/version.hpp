#pragma once
/// @file version.hpp
/// The schema version: written into every file (`/meta` attribute `schema_version`) and every
/// stream message header. Readers refuse any other version with SchemaMismatch.
#include <cstdint>

namespace drumbeat::schema {

/// Version of the event record, HDF5 layout, wire protocol and scene format (docs/DESIGN.md §3).
inline constexpr std::uint32_t kSchemaVersion = 1;

/// Software version string of this build (CMake project version).
inline constexpr const char* kSoftwareVersion = DRUMBEAT_VERSION;

} // namespace drumbeat::schema
