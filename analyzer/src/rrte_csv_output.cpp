#include "drumbeat/analyzer/rrte_csv_output.hpp"

#include <fmt/format.h>

namespace drumbeat::analyzer {

std::string RrteCsvOutput::grid_label(const RrteResult& r) {
    if (r.grid.kind == GridKind::cylindrical) {
        return fmt::format("cyl:{}x{}x{}", r.n, r.n_j, r.axial);
    }
    return fmt::format("{}x{}x{}", r.n, r.n_j, r.axial);
}

std::string RrteCsvOutput::window_label(const TimeWindow& w) {
    return fmt::format("{}:{}", w.t0, w.t1);
}

void RrteCsvOutput::write(std::ostream& out, const std::vector<RrteResult>& results) {
    out << "grid,window,map,i,j_or_z,value\n";
    for (const auto& r : results) {
        const std::string prefix = grid_label(r) + "," + window_label(r.window) + ",";
        const auto rows = [&](const MapRows& map, const char* name) {
            for (std::size_t i = 0; i < map.size(); ++i) {
                for (std::size_t j = 0; j < map[i].size(); ++j) {
                    out << prefix << name << ',' << i << ',' << j << ',';
                    if (map[i][j]) {
                        out << fmt::format("{:.17g}", *map[i][j]);
                    }
                    out << '\n';
                }
            }
        };
        rows(r.radial, "radial");
        rows(r.axial_map, "axial");
    }
}

} // namespace drumbeat::analyzer
