#include "drumbeat/analyzer/rrte_xdmf_output.hpp"

#include "drumbeat/analyzer/rrte_csv_output.hpp"
#include "drumbeat/schema/xdmf_writer.hpp"

#include <fmt/format.h>

namespace drumbeat::analyzer {

namespace {

void attribute(std::string& out, const char* name, const std::string& dims, const char* type,
               int precision, const std::string& ref) {
    out += fmt::format("      <Attribute Name=\"{0}\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
                       "        <DataItem Dimensions=\"{1}\" NumberType=\"{2}\" Precision=\"{3}\" "
                       "Format=\"HDF\">{4}/{0}</DataItem>\n"
                       "      </Attribute>\n",
                       name, dims, type, precision, ref);
}

} // namespace

std::string RrteXdmfOutput::render(const std::string& h5_file_name,
                                   const std::vector<RrteResult>& results,
                                   const FieldGeometry& geometry) {
    const std::string file = schema::XdmfWriter::xml_escape(h5_file_name);
    std::string out;
    for (std::size_t k = 0; k < results.size(); ++k) {
        const RrteResult& r = results[k];
        const std::string ref = fmt::format("{}:/rrte/{:03}/cells", file, k);
        const std::string cells = fmt::format("{} {} {}", r.axial, r.n_j, r.n);
        const std::string nodes = fmt::format("{} {} {}", r.axial + 1, r.n_j + 1, r.n + 1);
        out += fmt::format("    <Grid Name=\"{:03} grid {} window [{:.9g}, {:.9g}) s\" "
                           "GridType=\"Uniform\">\n",
                           k, schema::XdmfWriter::xml_escape(RrteCsvOutput::grid_label(r)),
                           r.window.t0, r.window.t1);
        if (r.grid.kind == GridKind::cartesian) {
            const double h = geometry.diameter / r.n;
            out += fmt::format(
                "      <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"{0}\"/>\n"
                "      <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
                "        <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
                "Format=\"XML\">0 {1:.17g} {1:.17g}</DataItem>\n"
                "        <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
                "Format=\"XML\">{2:.17g} {3:.17g} {3:.17g}</DataItem>\n"
                "      </Geometry>\n",
                nodes, -0.5 * geometry.diameter, geometry.length / r.axial, h);
        } else {
            out += fmt::format(
                "      <Topology TopologyType=\"3DSMesh\" Dimensions=\"{0}\"/>\n"
                "      <Geometry GeometryType=\"XYZ\">\n"
                "        <DataItem Dimensions=\"{0} 3\" NumberType=\"Float\" Precision=\"8\" "
                "Format=\"HDF\">{1}/nodes</DataItem>\n"
                "      </Geometry>\n",
                nodes, ref);
        }
        attribute(out, "rrte", cells, "Float", 8, ref);
        attribute(out, "energy", cells, "Float", 8, ref);
        attribute(out, "events", cells, "UInt", 8, ref);
        attribute(out, "particles", cells, "Float", 8, ref);
        out += "    </Grid>\n";
    }
    return schema::XdmfWriter::document(out);
}

void RrteXdmfOutput::write(const std::filesystem::path& xmf_path, const std::string& h5_file_name,
                           const std::vector<RrteResult>& results, const FieldGeometry& geometry) {
    schema::XdmfWriter::write_text(xmf_path, render(h5_file_name, results, geometry));
}

} // namespace drumbeat::analyzer
