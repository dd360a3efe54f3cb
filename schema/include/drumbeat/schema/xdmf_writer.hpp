#pragma once
/// @file xdmf_writer.hpp
/// The ParaView sidecar of a run file: RUN.xmf (XDMF 2, XML) next to RUN.h5, describing the
/// frames as a temporal collection of point sets.
///
/// One <Grid> per frame k, at <Time Value="/frames/time[k]">: topology Polyvertex (one vertex
/// per particle), geometry XYZ = hyperslab k of /frames/position (F×N×3, f4), node attributes
/// `species` (/particles/species, u1, scalar), `radius` (/particles/radius, f4, scalar, m) and
/// `velocity` (hyperslab k of /frames/velocity, f4, vector, m/s). Datasets are referenced as
/// "RUN.h5:/name" by file name only, so the pair of files can be moved together.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace drumbeat::schema {

class XdmfWriter {
public:
    /// The XML text for `frame_times.size()` frames of `particles` particles stored in the HDF5
    /// file named `h5_file_name` (a name relative to the .xmf's directory).
    [[nodiscard]] static std::string render(const std::string& h5_file_name, std::size_t particles,
                                            const std::vector<double>& frame_times);
    /// Writes render(...) to `xmf_path` atomically (a temporary file renamed over it). IoError
    /// naming the path if it cannot be written.
    static void write(const std::filesystem::path& xmf_path, const std::string& h5_file_name,
                      std::size_t particles, const std::vector<double>& frame_times);

    /// A complete XDMF 2 document: the XML declaration, <Xdmf Version="2.0"> and one <Domain>
    /// holding `domain` (the <Grid> elements, already indented by four spaces).
    [[nodiscard]] static std::string document(const std::string& domain);
    /// `s` with & < > " ' replaced by XML entities (for names and paths inside the XML).
    [[nodiscard]] static std::string xml_escape(const std::string& s);
    /// Writes `text` to `path` atomically (PATH.tmp, then renamed over PATH); IoError naming the
    /// path if it cannot. Shared with the analyzer's XDMF of RRTE fields.
    static void write_text(const std::filesystem::path& path, const std::string& text);
};

} // namespace drumbeat::schema
