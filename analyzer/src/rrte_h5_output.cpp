#include "drumbeat/analyzer/rrte_h5_output.hpp"

#include "drumbeat/analyzer/rrte_csv_output.hpp"
#include "drumbeat/schema/error.hpp"
#include "h5_write.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>
#include <limits>

namespace drumbeat::analyzer {

namespace {

using namespace h5w;

/// Grid order (i slowest, z fastest) to the (z, j, i) order of XDMF/VTK (i fastest).
template <typename T>
std::vector<T> zji(const std::vector<T>& flat, const RrteResult& r) {
    std::vector<T> out(flat.size());
    std::size_t m = 0;
    for (int k = 0; k < r.axial; ++k) {
        for (int j = 0; j < r.n_j; ++j) {
            for (int i = 0; i < r.n; ++i) {
                out[m++] = flat[static_cast<std::size_t>((i * r.n_j + j) * r.axial + k)];
            }
        }
    }
    return out;
}

/// Node coordinates (z, j, i, xyz) of a cylindrical grid: rings r_i = i·D/(2n), sectors
/// θ_j = 2πj/n_j, planes z_k = k·L/axial; the seam θ = 2π repeats θ = 0.
std::vector<double> cylinder_nodes(const RrteResult& r, double diameter, double length) {
    std::vector<double> out;
    out.reserve(static_cast<std::size_t>((r.axial + 1) * (r.n_j + 1) * (r.n + 1) * 3));
    const double two_pi = 6.283185307179586;
    for (int k = 0; k <= r.axial; ++k) {
        for (int j = 0; j <= r.n_j; ++j) {
            const double th = two_pi * j / r.n_j;
            for (int i = 0; i <= r.n; ++i) {
                const double rad = 0.5 * diameter * i / r.n;
                out.insert(out.end(),
                           {rad * std::cos(th), rad * std::sin(th), length * k / r.axial});
            }
        }
    }
    return out;
}

void field_datasets(hid_t group, const RrteResult& r, const RrteField& f, double diameter,
                    double length, const std::string& file) {
    const Handle g(H5Gcreate2(group, "cells", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                   "cannot create cells group in " + file);
    const std::vector<hsize_t> dims = {static_cast<hsize_t>(r.axial), static_cast<hsize_t>(r.n_j),
                                       static_cast<hsize_t>(r.n)};
    dataset(g.get(), "energy", dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, zji(f.energy, r), file);
    dataset(g.get(), "events", dims, H5T_STD_U64LE, H5T_NATIVE_UINT64, zji(f.events, r), file);
    dataset(g.get(), "particles", dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, zji(f.particles, r),
            file);
    dataset(g.get(), "rrte", dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, zji(f.rrte, r), file);
    if (r.grid.kind == GridKind::cylindrical) {
        dataset(g.get(), "nodes", {dims[0] + 1, dims[1] + 1, dims[2] + 1, 3}, H5T_IEEE_F64LE,
                H5T_NATIVE_DOUBLE, cylinder_nodes(r, diameter, length), file);
    }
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
    dataset(group, name, {rows.size(), cols}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, file);
}

} // namespace

void RrteH5Output::write(const std::filesystem::path& path, const std::vector<RrteResult>& results,
                         const std::vector<RrteField>& fields, const FieldGeometry& geometry,
                         const std::string& run_id, const std::string& source, bool complete) {
    if (!fields.empty() && fields.size() != results.size()) {
        throw InternalError(
            fmt::format("RrteH5Output: {} fields for {} results", fields.size(), results.size()));
    }
    const std::string file = path.string();
    const Handle f(create_memory_file(path), H5Fclose,
                   fmt::format("cannot create HDF5 output file {}", file));
    attr_string(f.get(), "run_id", run_id, file);
    attr_string(f.get(), "source", source, file);
    attr_scalar<std::uint8_t>(f.get(), "complete", H5T_STD_U8LE, H5T_NATIVE_UINT8, complete ? 1 : 0,
                              file);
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
        if (!fields.empty()) {
            field_datasets(g.get(), r, fields[k], geometry.diameter, geometry.length, file);
        }
    }
    save_memory_file(f.get(), path);
}

} // namespace drumbeat::analyzer
