#pragma once
/// @file core_run.hpp
/// One open run file for the Python module: the analyzer's FileSource and the analyses of
/// drumbeat-analyze over it, with their results as numpy arrays (docs/PYTHON.md). Arguments
/// arrive in the CLI's words (grids "20" or "20x20x10", windows "T0:T1") and are validated by the
/// analyzer's own parsers, so bad input fails with the CLI's messages.
#include "drumbeat/analyzer/file_source.hpp"

#include <optional>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <string>
#include <vector>

namespace drumbeat::python {

namespace py = pybind11;

using Strings = std::vector<std::string>;

class CoreRun {
public:
    explicit CoreRun(const std::string& path);

    [[nodiscard]] py::dict info() const;
    [[nodiscard]] py::dict meta() const;
    [[nodiscard]] py::list rrte(const Strings& grids, const Strings& windows,
                                const std::string& pairs, const std::string& normalize,
                                const std::string& time_norm, double min_particles,
                                bool cylindrical, unsigned threads) const;
    [[nodiscard]] py::dict si(const std::string& grid, const std::string& method,
                              std::optional<int> slabs, int repeats, std::uint64_t seed,
                              const Strings& windows) const;
    [[nodiscard]] py::dict lacey(const std::string& grid, bool cylindrical, int n_min,
                                 const Strings& windows) const;
    [[nodiscard]] py::list spectrum(const Strings& windows, const std::string& pairs, int bins,
                                    double e_min, double e_max) const;
    [[nodiscard]] py::dict timeseries(double width, double step, const std::string& pairs,
                                      const std::string& time_norm, const std::string& grid,
                                      const std::string& method, std::optional<int> slabs,
                                      int repeats, std::uint64_t seed) const;
    [[nodiscard]] py::dict repose(const Strings& windows, double z_lo, double z_hi,
                                  double column_width, double wall_margin) const;
    [[nodiscard]] py::dict events(const Strings& windows, const Strings& columns) const;
    [[nodiscard]] py::dict frames(const Strings& windows, bool velocities) const;

private:
    analyzer::FileSource m_src;
};

} // namespace drumbeat::python
