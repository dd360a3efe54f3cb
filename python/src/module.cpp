/// The compiled core of the Python package `drumbeat` (python/drumbeat/__init__.py wraps it;
/// docs/PYTHON.md). Errors of the analyzer become Python exceptions carrying the CLI's one-line
/// message: ConfigError → ValueError (bad input), IoError and SchemaMismatch → OSError (files
/// that cannot be read, of another schema version, or corrupt).
#include "convert.hpp"
#include "core_run.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/version.hpp"
#include "live_stream.hpp"

#include <pybind11/stl.h>

namespace py = pybind11;
using drumbeat::python::CoreRun;
using drumbeat::python::LiveStream;

PYBIND11_MODULE(_core, m) {
    m.doc() = "Compiled core of drumbeat (use the package `drumbeat`, not this module).";
    py::register_exception_translator([](std::exception_ptr p) {
        using drumbeat::python::one_line;
        try {
            if (p) {
                std::rethrow_exception(p);
            }
        } catch (const drumbeat::ConfigError& e) {
            PyErr_SetString(PyExc_ValueError, one_line(e.what()).c_str());
        } catch (const drumbeat::IoError& e) {
            PyErr_SetString(PyExc_OSError, one_line(e.what()).c_str());
        } catch (const drumbeat::SchemaMismatch& e) {
            PyErr_SetString(PyExc_OSError, one_line(e.what()).c_str());
        }
    });
    py::class_<CoreRun>(m, "CoreRun")
        .def(py::init<const std::string&>(), py::arg("path"))
        .def("info", &CoreRun::info)
        .def("meta", &CoreRun::meta)
        .def("rrte", &CoreRun::rrte, py::arg("grids"), py::arg("windows"), py::arg("pairs"),
             py::arg("normalize"), py::arg("time_norm"), py::arg("min_particles"),
             py::arg("cylindrical"), py::arg("threads") = 0u)
        .def("si", &CoreRun::si, py::arg("grid"), py::arg("method"), py::arg("slabs"),
             py::arg("repeats"), py::arg("seed"), py::arg("windows"))
        .def("lacey", &CoreRun::lacey, py::arg("grid"), py::arg("cylindrical"), py::arg("n_min"),
             py::arg("windows"))
        .def("spectrum", &CoreRun::spectrum, py::arg("windows"), py::arg("pairs"), py::arg("bins"),
             py::arg("e_min"), py::arg("e_max"))
        .def("timeseries", &CoreRun::timeseries, py::arg("width"), py::arg("step"),
             py::arg("pairs"), py::arg("time_norm"), py::arg("grid"), py::arg("method"),
             py::arg("slabs"), py::arg("repeats"), py::arg("seed"))
        .def("repose", &CoreRun::repose, py::arg("windows"), py::arg("z_lo"), py::arg("z_hi"),
             py::arg("column_width"), py::arg("wall_margin"))
        .def("events", &CoreRun::events, py::arg("windows"), py::arg("columns"))
        .def("frames", &CoreRun::frames, py::arg("windows"), py::arg("velocities"));
    py::class_<LiveStream>(m, "LiveStream")
        .def(py::init<const std::string&, bool, double, const std::string&, const std::string&,
                      double>(),
             py::arg("endpoint"), py::arg("listen"), py::arg("every"), py::arg("grid"),
             py::arg("pairs"), py::arg("idle_timeout"))
        .def("next", &LiveStream::next)
        .def_property_readonly("endpoint", &LiveStream::endpoint);
}
