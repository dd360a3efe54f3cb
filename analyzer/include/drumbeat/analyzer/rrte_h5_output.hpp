#pragma once
/// @file rrte_h5_output.hpp
/// RRTE maps as HDF5 (`drumbeat-analyze rrte --format h5 --out maps.h5`). Layout:
///   /            attributes run_id (string), source (string, the run file), results (u8)
///   /rrte/NNN    one group per (grid, window) result, NNN = 000, 001, … in output order,
///                attributes grid (label "20x20x10"), kind ("cartesian"|"cylindrical"), n,
///                n_j, axial (i4), t0, t1 (f8, s), pairs (string, comma list), events (u8),
///                energy (f8, J), total_rrte (f8, NaN if undefined), normalize, time_norm
///                (strings), min_particles (f8), frames (u8)
///   /rrte/NNN/radial  f8 (n, n_j)     rows i, columns j; NaN where undefined
///   /rrte/NNN/axial   f8 (n, axial)   rows i, columns z; NaN where undefined
#include "drumbeat/analyzer/rrte.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace drumbeat::analyzer {

class RrteH5Output {
public:
    /// Creates (truncates) `path`; IoError if it cannot be written.
    static void write(const std::filesystem::path& path, const std::vector<RrteResult>& results,
                      const std::string& run_id, const std::string& source);
};

} // namespace drumbeat::analyzer
