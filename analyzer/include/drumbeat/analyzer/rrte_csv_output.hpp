#pragma once
/// @file rrte_csv_output.hpp
/// RRTE maps as CSV (`drumbeat-analyze rrte --format csv`): header
///   grid,window,map,i,j_or_z,value
/// then one row per map cell — map `radial` (i, j) and `axial` (i, z) — of every result in
/// order; `grid` is GridSpec::label() (N' filled in), `window` "t0:t1" in s, value empty where
/// the cell is undefined (JSON null). Numbers are written with 17 significant digits.
#include "drumbeat/analyzer/rrte.hpp"

#include <ostream>
#include <vector>

namespace drumbeat::analyzer {

class RrteCsvOutput {
public:
    static void write(std::ostream& out, const std::vector<RrteResult>& results);
    /// The label of a result's grid with N' (and sectors) resolved: "20x20x10", "cyl:10x36x20".
    [[nodiscard]] static std::string grid_label(const RrteResult& result);
    /// "t0:t1" with the shortest exact decimal form of each end.
    [[nodiscard]] static std::string window_label(const TimeWindow& window);
};

} // namespace drumbeat::analyzer
