#pragma once
/// @file run_provenance.hpp
/// Where a run file came from when drumbeat did not simulate it: the `/meta` attribute
/// `imported_from` (string, a JSON object) that `drumbeat-analyze import` sets on a run built from
/// another solver's export (docs/IMPORT.md, docs/HDF5_LAYOUT.md). Absent in simulated and recorded
/// runs. Written on a closed run file (after RunFileWriter::close), before it is renamed into
/// place.
#include <filesystem>
#include <optional>
#include <string>

namespace drumbeat::schema {

/// Sets `/meta` attribute imported_from = `json` on the closed run file `path` (IoError if the
/// file cannot be opened for writing).
void write_import_provenance(const std::filesystem::path& path, const std::string& json);

/// The `/meta` attribute imported_from of the run file `path`, nullopt when absent.
[[nodiscard]] std::optional<std::string> read_import_provenance(const std::filesystem::path& path);

} // namespace drumbeat::schema
