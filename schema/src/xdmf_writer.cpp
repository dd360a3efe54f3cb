#include "drumbeat/schema/xdmf_writer.hpp"

#include "drumbeat/schema/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <system_error>

namespace drumbeat::schema {

std::string XdmfWriter::xml_escape(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    for (const char c : s) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&apos;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

namespace {

/// Frame k of an F×N×3 dataset as an N×3 hyperslab (start k 0 0, stride 1 1 1, count 1 N 3).
void append_slab(std::string& out, const std::string& ref, std::size_t k, std::size_t frames,
                 std::size_t n, const char* indent) {
    out += fmt::format(
        "{0}<DataItem ItemType=\"HyperSlab\" Dimensions=\"{2} 3\" Type=\"HyperSlab\">\n"
        "{0}  <DataItem Dimensions=\"3 3\" Format=\"XML\">{1} 0 0 1 1 1 1 {2} 3</DataItem>\n"
        "{0}  <DataItem Dimensions=\"{3} {2} 3\" NumberType=\"Float\" Precision=\"4\" "
        "Format=\"HDF\">{4}</DataItem>\n"
        "{0}</DataItem>\n",
        indent, k, n, frames, ref);
}

} // namespace

std::string XdmfWriter::render(const std::string& h5_file_name, std::size_t particles,
                               const std::vector<double>& frame_times) {
    const std::string file = xml_escape(h5_file_name);
    const std::size_t frames = frame_times.size();
    const std::size_t n = particles;
    std::string out;
    out.reserve(512 + frames * 1400);
    out += "    <Grid Name=\"frames\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t k = 0; k < frames; ++k) {
        out += fmt::format("      <Grid Name=\"frame_{}\" GridType=\"Uniform\">\n"
                           "        <Time Value=\"{:.17g}\"/>\n"
                           "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" "
                           "NodesPerElement=\"1\"/>\n"
                           "        <Geometry GeometryType=\"XYZ\">\n",
                           k, frame_times[k], n);
        append_slab(out, file + ":/frames/position", k, frames, n, "          ");
        out += fmt::format(
            "        </Geometry>\n"
            "        <Attribute Name=\"species\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            "          <DataItem Dimensions=\"{0}\" NumberType=\"UChar\" Precision=\"1\" "
            "Format=\"HDF\">{1}:/particles/species</DataItem>\n"
            "        </Attribute>\n"
            "        <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            "          <DataItem Dimensions=\"{0}\" NumberType=\"Float\" Precision=\"4\" "
            "Format=\"HDF\">{1}:/particles/radius</DataItem>\n"
            "        </Attribute>\n"
            "        <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n",
            n, file);
        append_slab(out, file + ":/frames/velocity", k, frames, n, "          ");
        out += "        </Attribute>\n"
               "      </Grid>\n";
    }
    out += "    </Grid>\n";
    return document(out);
}

std::string XdmfWriter::document(const std::string& domain) {
    return "<?xml version=\"1.0\" ?>\n"
           "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
           "<Xdmf Version=\"2.0\">\n"
           "  <Domain>\n" +
           domain +
           "  </Domain>\n"
           "</Xdmf>\n";
}

void XdmfWriter::write(const std::filesystem::path& xmf_path, const std::string& h5_file_name,
                       std::size_t particles, const std::vector<double>& frame_times) {
    write_text(xmf_path, render(h5_file_name, particles, frame_times));
}

void XdmfWriter::write_text(const std::filesystem::path& xmf_path, const std::string& text) {
    std::filesystem::path tmp = xmf_path;
    tmp += ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) {
        throw IoError(
            fmt::format("XDMF sidecar {}: cannot create ({})", tmp.string(), std::strerror(errno)));
    }
    const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const int err = errno;
    const bool closed = std::fclose(f) == 0;
    if (!wrote || !closed) {
        std::remove(tmp.c_str());
        throw IoError(fmt::format("XDMF sidecar {}: write failed ({})", tmp.string(),
                                  std::strerror(wrote ? errno : err)));
    }
    std::error_code ec;
    std::filesystem::rename(tmp, xmf_path, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw IoError(fmt::format("XDMF sidecar {}: cannot rename from {} ({})", xmf_path.string(),
                                  tmp.string(), ec.message()));
    }
}

} // namespace drumbeat::schema
