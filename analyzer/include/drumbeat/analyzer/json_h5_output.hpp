#pragma once
/// @file json_h5_output.hpp
/// `--format h5` of the analyses other than rrte (info, si, lacey, spectrum, timeseries,
/// compare, repose): the command's JSON result written as an HDF5 tree with the same names, so
/// that a script reads `f["frames/000"].attrs["si"]` where the JSON has `frames[0].si`:
///   object                → group (the root for the top level)
///   number, bool, string  → attribute of the enclosing group (f8 or i8/u8, u1, string)
///   null                  → f8 attribute NaN
///   array of numbers/nulls          → f8 dataset (N), null → NaN
///   array of equal-length arrays of numbers/nulls → f8 dataset (N, M)
///   array of strings      → string dataset (N)
///   array of objects      → group whose members are 000, 001, … (one group per element)
///   anything else (mixed arrays, deeper nesting) → string attribute holding its JSON text
/// A top-level array becomes groups 000, 001, … under the root. The root also carries the
/// attribute `format` = "drumbeat-analyze json-h5 v1".
#include <filesystem>
#include <nlohmann/json.hpp>

namespace drumbeat::analyzer {

class JsonH5Output {
public:
    /// Creates (truncates) `path`; IoError if it cannot be written.
    static void write(const std::filesystem::path& path, const nlohmann::json& result);
};

} // namespace drumbeat::analyzer
