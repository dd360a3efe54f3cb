#include "drumbeat/analyzer/rrte_h5_output.hpp"

#include "drumbeat/analyzer/rrte_csv_output.hpp"
#include "drumbeat/schema/error.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>
#include <limits>

namespace drumbeat::analyzer {

namespace {

/// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
public:
    Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : m_id(id), m_close(close) {
        if (id < 0) {
            throw IoError(what);
        }
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { m_close(m_id); }
    [[nodiscard]] hid_t get() const noexcept { return m_id; }

private:
    hid_t m_id;
    herr_t (*m_close)(hid_t);
};

void check(herr_t status, const std::string& what) {
    if (status < 0) {
        throw IoError(what);
    }
}

void attr_string(hid_t obj, const char* name, const std::string& value, const std::string& file) {
    const Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
    check(H5Tset_size(type.get(), std::max<std::size_t>(1, value.size())), "H5Tset_size");
    check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "H5Tset_strpad");
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
    const Handle attr(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose, fmt::format("cannot write attribute {} in {}", name, file));
    const std::string padded = value.empty() ? std::string(1, '\0') : value;
    check(H5Awrite(attr.get(), type.get(), padded.data()), "H5Awrite " + std::string(name));
}

template <typename T>
void attr_scalar(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, T value,
                 const std::string& file) {
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
    const Handle attr(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose, fmt::format("cannot write attribute {} in {}", name, file));
    check(H5Awrite(attr.get(), mem_type, &value), "H5Awrite " + std::string(name));
}

void map_dataset(hid_t group, const char* name, const MapRows& rows, std::size_t cols,
                 const std::string& file) {
    std::vector<double> data;
    data.reserve(rows.size() * cols);
    for (const auto& row : rows) {
        for (std::size_t j = 0; j < cols; ++j) {
            data.push_back(j < row.size() && row[j] ? *row[j]
                                                    : std::numeric_limits<double>::quiet_NaN());
        }
    }
    const hsize_t dims[2] = {rows.size(), cols};
    const Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose, "H5Screate_simple");
    const Handle set(
        H5Dcreate2(group, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        H5Dclose, fmt::format("cannot create dataset {} in {}", name, file));
    if (!data.empty()) {
        check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
              fmt::format("cannot write dataset {} in {}", name, file));
    }
}

} // namespace

void RrteH5Output::write(const std::filesystem::path& path, const std::vector<RrteResult>& results,
                         const std::string& run_id, const std::string& source) {
    const std::string file = path.string();
    const Handle f(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                   fmt::format("cannot create HDF5 output file {}", file));
    attr_string(f.get(), "run_id", run_id, file);
    attr_string(f.get(), "source", source, file);
    attr_scalar<std::uint64_t>(f.get(), "results", H5T_STD_U64LE, H5T_NATIVE_UINT64, results.size(),
                               file);
    const Handle top(H5Gcreate2(f.get(), "rrte", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                     "cannot create /rrte in " + file);
    for (std::size_t k = 0; k < results.size(); ++k) {
        const RrteResult& r = results[k];
        const std::string name = fmt::format("{:03}", k);
        const Handle g(H5Gcreate2(top.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       H5Gclose, fmt::format("cannot create /rrte/{} in {}", name, file));
        attr_string(g.get(), "grid", RrteCsvOutput::grid_label(r), file);
        attr_string(g.get(), "kind",
                    r.grid.kind == GridKind::cartesian ? "cartesian" : "cylindrical", file);
        attr_scalar<int>(g.get(), "n", H5T_STD_I32LE, H5T_NATIVE_INT, r.n, file);
        attr_scalar<int>(g.get(), "n_j", H5T_STD_I32LE, H5T_NATIVE_INT, r.n_j, file);
        attr_scalar<int>(g.get(), "axial", H5T_STD_I32LE, H5T_NATIVE_INT, r.axial, file);
        attr_scalar<double>(g.get(), "t0", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, r.window.t0, file);
        attr_scalar<double>(g.get(), "t1", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, r.window.t1, file);
        attr_string(g.get(), "pairs", fmt::format("{}", fmt::join(r.pairs, ",")), file);
        attr_scalar<std::uint64_t>(g.get(), "events", H5T_STD_U64LE, H5T_NATIVE_UINT64, r.events,
                                   file);
        attr_scalar<double>(g.get(), "energy", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, r.energy, file);
        attr_scalar<double>(g.get(), "total_rrte", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                            r.total_rrte.value_or(std::numeric_limits<double>::quiet_NaN()), file);
        attr_string(g.get(), "normalize", to_string(r.normalize), file);
        attr_string(g.get(), "time_norm", to_string(r.time_norm), file);
        attr_scalar<double>(g.get(), "min_particles", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                            r.min_particles, file);
        attr_scalar<std::uint64_t>(g.get(), "frames", H5T_STD_U64LE, H5T_NATIVE_UINT64, r.frames,
                                   file);
        map_dataset(g.get(), "radial", r.radial, static_cast<std::size_t>(r.n_j), file);
        map_dataset(g.get(), "axial", r.axial_map, static_cast<std::size_t>(r.axial), file);
    }
}

} // namespace drumbeat::analyzer
