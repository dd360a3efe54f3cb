#pragma once
/// @file convert.hpp
/// Conversions between the analyzer's results and Python objects for the `drumbeat` module:
/// JSON trees to dicts/lists, optional values to NaN, map rows to numpy arrays.
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/schema/error.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <string>
#include <vector>

namespace drumbeat::python {

namespace py = pybind11;

/// A JSON tree as Python objects (dict, list, str, int, float, bool, None).
[[nodiscard]] py::object to_py(const nlohmann::json& j);

/// The value, or NaN when undefined.
[[nodiscard]] inline double or_nan(const std::optional<double>& v) {
    return v ? *v : std::numeric_limits<double>::quiet_NaN();
}

/// Rows × columns of a map (NaN for undefined cells); `mask` receives True where undefined.
[[nodiscard]] py::array_t<double> map_array(const analyzer::MapRows& rows,
                                            py::array_t<bool>* mask = nullptr);

/// A 1-D numpy array holding a copy of `values`.
template <class T>
[[nodiscard]] py::array_t<T> array_of(const std::vector<T>& values) {
    py::array_t<T> a(static_cast<py::ssize_t>(values.size()));
    std::copy(values.begin(), values.end(), a.mutable_data());
    return a;
}

/// A numpy array of shape `shape` holding a copy of `values` (row-major; sizes must agree).
template <class T>
[[nodiscard]] py::array_t<T> array_of(const std::vector<T>& values,
                                      std::vector<py::ssize_t> shape) {
    py::array_t<T> a(shape);
    std::copy(values.begin(), values.end(), a.mutable_data());
    return a;
}

/// One line: newlines in a message become spaces (the CLI's error lines; error.hpp).
using drumbeat::one_line;

} // namespace drumbeat::python
