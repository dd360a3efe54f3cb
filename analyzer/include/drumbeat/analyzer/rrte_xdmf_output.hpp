#pragma once
/// @file rrte_xdmf_output.hpp
/// The ParaView description of an RRTE HDF5 output (`rrte --format h5 --out MAPS.h5` writes
/// MAPS.xmf beside it): XDMF 2, one <Grid> per result (grid × window), cell-centred attributes
/// `rrte`, `energy`, `events` and `particles` read from /rrte/NNN/cells/* of MAPS.h5
/// (RrteH5Output). Cartesian grids are a 3DCoRectMesh over the drum's bounding box
/// (origin (0, −D/2, −D/2) and spacing (L/N', D/N, D/N), both in XDMF's z, y, x order);
/// cylindrical grids a 3DSMesh whose corners are /rrte/NNN/cells/nodes. Undefined cells hold
/// NaN (ParaView: Threshold, or a colour map's NaN colour). The HDF5 file is named relative to
/// the .xmf, so the two files move together.
#include "drumbeat/analyzer/rrte_h5_output.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace drumbeat::analyzer {

class RrteXdmfOutput {
public:
    [[nodiscard]] static std::string render(const std::string& h5_file_name,
                                            const std::vector<RrteResult>& results,
                                            const FieldGeometry& geometry);
    /// Writes render(...) to `xmf_path` atomically; IoError naming the path if it cannot.
    static void write(const std::filesystem::path& xmf_path, const std::string& h5_file_name,
                      const std::vector<RrteResult>& results, const FieldGeometry& geometry);
};

} // namespace drumbeat::analyzer
