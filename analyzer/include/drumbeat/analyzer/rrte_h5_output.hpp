#pragma once
/// @file rrte_h5_output.hpp
/// RRTE maps as HDF5 (`drumbeat-analyze rrte --format h5 --out maps.h5`). Layout:
///   /            attributes run_id (string), source (string, the run file), results (u8),
///                complete (u1: the run file was complete)
///   /rrte/NNN    one group per (grid, window) result, NNN = 000, 001, … in output order,
///                attributes grid (label "20x20x10"), kind ("cartesian"|"cylindrical"), n,
///                n_j, axial (i4), t0, t1 (f8, s), pairs (string, comma list), events (u8),
///                energy (f8, J), total_rrte (f8, NaN if undefined), normalize, time_norm
///                (strings), min_particles (f8), frames (u8)
///   /rrte/NNN/radial  f8 (n, n_j)     rows i, columns j; NaN where undefined
///   /rrte/NNN/axial   f8 (n, axial)   rows i, columns z; NaN where undefined
///   /rrte/NNN/cells/{energy (f8, J), events (u8), particles (f8), rrte (f8, NaN undefined)}
///                     (axial, n_j, n): the 3-D field (RrteField), z slowest and i fastest, the
///                     order of XDMF/VTK structured data; cylindrical grids also get
///                     /rrte/NNN/cells/nodes f8 (axial+1, n_j+1, n+1, 3), the cell corners (m).
///                     Written when fields are given (the CLI always gives them) and described
///                     for ParaView by RrteXdmfOutput.
#include "drumbeat/analyzer/rrte.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace drumbeat::analyzer {

/// The drum the grids cover (m).
struct FieldGeometry {
    double diameter = 0.0;
    double length = 0.0;
};

class RrteH5Output {
public:
    /// Creates (truncates) `path`; IoError if it cannot be written. `fields` is empty or one per
    /// result. `complete` (root attribute, u1) is the source run's /meta complete.
    static void write(const std::filesystem::path& path, const std::vector<RrteResult>& results,
                      const std::vector<RrteField>& fields, const FieldGeometry& geometry,
                      const std::string& run_id, const std::string& source, bool complete = true);
};

} // namespace drumbeat::analyzer
