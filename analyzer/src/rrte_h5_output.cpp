#include "drumbeat/analyzer/rrte_h5_output.hpp"

#include "drumbeat/analyzer/rrte_csv_output.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/h5_tree_writer.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <limits>

namespace drumbeat::analyzer {

namespace {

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

void field_datasets(schema::H5TreeWriter& out, const std::string& group, const RrteResult& r,
                    const RrteField& f, double diameter, double length) {
    const std::string g = group + "/cells";
    out.group(g);
    const std::vector<std::size_t> dims = {static_cast<std::size_t>(r.axial),
                                           static_cast<std::size_t>(r.n_j),
                                           static_cast<std::size_t>(r.n)};
    out.dataset<double>(g + "/energy", dims, zji(f.energy, r));
    out.dataset<std::uint64_t>(g + "/events", dims, zji(f.events, r));
    out.dataset<double>(g + "/particles", dims, zji(f.particles, r));
    out.dataset<double>(g + "/rrte", dims, zji(f.rrte, r));
    if (r.grid.kind == GridKind::cylindrical) {
        out.dataset<double>(g + "/nodes", {dims[0] + 1, dims[1] + 1, dims[2] + 1, 3},
                            cylinder_nodes(r, diameter, length));
    }
}

void map_dataset(schema::H5TreeWriter& out, const std::string& path, const MapRows& rows,
                 std::size_t cols) {
    std::vector<double> data;
    data.reserve(rows.size() * cols);
    for (const auto& row : rows) {
        for (std::size_t j = 0; j < cols; ++j) {
            data.push_back(j < row.size() && row[j] ? *row[j]
                                                    : std::numeric_limits<double>::quiet_NaN());
        }
    }
    out.dataset<double>(path, {rows.size(), cols}, data);
}

} // namespace

void RrteH5Output::write(const std::filesystem::path& path, const std::vector<RrteResult>& results,
                         const std::vector<RrteField>& fields, const FieldGeometry& geometry,
                         const std::string& run_id, const std::string& source, bool complete) {
    if (!fields.empty() && fields.size() != results.size()) {
        throw InternalError(
            fmt::format("RrteH5Output: {} fields for {} results", fields.size(), results.size()));
    }
    schema::H5TreeWriter out(path);
    out.attribute("/", "run_id", run_id);
    out.attribute("/", "source", source);
    out.attribute<std::uint8_t>("/", "complete", complete ? 1 : 0);
    out.attribute<std::uint64_t>("/", "results", results.size());
    out.group("/rrte");
    for (std::size_t k = 0; k < results.size(); ++k) {
        const RrteResult& r = results[k];
        const std::string g = fmt::format("/rrte/{:03}", k);
        out.group(g);
        out.attribute(g, "grid", RrteCsvOutput::grid_label(r));
        out.attribute(
            g, "kind",
            std::string(r.grid.kind == GridKind::cartesian ? "cartesian" : "cylindrical"));
        out.attribute<std::int32_t>(g, "n", r.n);
        out.attribute<std::int32_t>(g, "n_j", r.n_j);
        out.attribute<std::int32_t>(g, "axial", r.axial);
        out.attribute<double>(g, "t0", r.window.t0);
        out.attribute<double>(g, "t1", r.window.t1);
        out.attribute(g, "pairs", fmt::format("{}", fmt::join(r.pairs, ",")));
        out.attribute<std::uint64_t>(g, "events", r.events);
        out.attribute<double>(g, "energy", r.energy);
        out.attribute<double>(g, "total_rrte",
                              r.total_rrte.value_or(std::numeric_limits<double>::quiet_NaN()));
        out.attribute(g, "normalize", std::string(to_string(r.normalize)));
        out.attribute(g, "time_norm", std::string(to_string(r.time_norm)));
        out.attribute<double>(g, "min_particles", r.min_particles);
        out.attribute<std::uint64_t>(g, "frames", r.frames);
        map_dataset(out, g + "/radial", r.radial, static_cast<std::size_t>(r.n_j));
        map_dataset(out, g + "/axial", r.axial_map, static_cast<std::size_t>(r.axial));
        if (!fields.empty()) {
            field_datasets(out, g, r, fields[k], geometry.diameter, geometry.length);
        }
    }
    out.save();
}

} // namespace drumbeat::analyzer
