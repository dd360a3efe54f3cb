#include "convert.hpp"

#include <limits>

namespace drumbeat::python {

py::object to_py(const nlohmann::json& j) {
    switch (j.type()) {
    case nlohmann::json::value_t::null:
        return py::none();
    case nlohmann::json::value_t::boolean:
        return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
        return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
        return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
        return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
        return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
        py::list l;
        for (const auto& v : j) {
            l.append(to_py(v));
        }
        return l;
    }
    case nlohmann::json::value_t::object: {
        py::dict d;
        for (const auto& [k, v] : j.items()) {
            d[py::str(k)] = to_py(v);
        }
        return d;
    }
    default:
        return py::none();
    }
}

py::array_t<double> map_array(const analyzer::MapRows& rows, py::array_t<bool>* mask) {
    const auto n = static_cast<py::ssize_t>(rows.size());
    const auto m = static_cast<py::ssize_t>(rows.empty() ? 0 : rows.front().size());
    py::array_t<double> a({n, m});
    auto v = a.mutable_unchecked<2>();
    py::array_t<bool> undefined({n, m});
    auto u = undefined.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i) {
        const auto& row = rows[static_cast<std::size_t>(i)];
        for (py::ssize_t k = 0; k < m; ++k) {
            const auto& x = row[static_cast<std::size_t>(k)];
            v(i, k) = or_nan(x);
            u(i, k) = !x.has_value();
        }
    }
    if (mask != nullptr) {
        *mask = std::move(undefined);
    }
    return a;
}

} // namespace drumbeat::python
