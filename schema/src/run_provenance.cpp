#include "drumbeat/schema/run_provenance.hpp"

#include "h5_file_open.hpp"
#include "h5_handle.hpp"
#include "h5_io.hpp"

#include <fmt/format.h>

namespace drumbeat::schema {

namespace {
constexpr const char* kAttribute = "imported_from";
}

void write_import_provenance(const std::filesystem::path& path, const std::string& json) {
    h5_quiet_errors();
    const auto where = fmt::format("file {}", path.string());
    const auto file = h5_open_file(path, H5F_ACC_RDWR, H5P_DEFAULT, "H5Fopen", where);
    const auto meta = H5Handle::group(H5Gopen2(file.get(), "/meta", H5P_DEFAULT), where);
    h5_write_string_attribute(meta.get(), kAttribute, json, where + ", /meta");
    h5_check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "H5Fflush", where);
}

std::optional<std::string> read_import_provenance(const std::filesystem::path& path) {
    h5_quiet_errors();
    const auto where = fmt::format("file {}", path.string());
    const auto file = h5_open_file(path, H5F_ACC_RDONLY, H5P_DEFAULT, "H5Fopen", where);
    const auto meta = H5Handle::group(H5Gopen2(file.get(), "/meta", H5P_DEFAULT), where);
    if (!h5_has_attribute(meta.get(), kAttribute, where)) {
        return std::nullopt;
    }
    return h5_read_string_attribute(meta.get(), kAttribute, where + ", /meta");
}

} // namespace drumbeat::schema
