#pragma once
/// @file output_file.hpp
/// An analysis output written whole or not at all: the writer writes to a temporary name in the
/// destination's directory (".NAME.tmp-PID-K", so a rename cannot cross file systems) and
/// commit() renames it onto the destination. An OutputFile destroyed before commit() (a write
/// failed: full disk, quota, an exception) removes the temporary, so a failed run leaves
/// neither a partial file nor an empty one, and an existing file of that name stays as it was.
///
///   OutputFile out("maps.h5");
///   write_everything(out.temp_path()); // throws on failure: the temporary is removed
///   out.commit();                      // maps.h5 appears complete
///
/// A destination that exists and is neither a regular file nor a directory (a FIFO, a terminal,
/// /dev/null, /dev/stdout, also through a symlink) is written through as given: temp_path() is
/// the destination itself, commit() does nothing and nothing is ever removed.
#include <filesystem>

namespace drumbeat::analyzer {

class OutputFile {
public:
    explicit OutputFile(std::filesystem::path destination);
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;
    ~OutputFile();

    [[nodiscard]] const std::filesystem::path& temp_path() const noexcept { return m_temp; }
    [[nodiscard]] const std::filesystem::path& destination() const noexcept { return m_dest; }
    /// Renames the temporary onto the destination (IoError naming both on failure).
    void commit();

private:
    std::filesystem::path m_dest;
    std::filesystem::path m_temp;
    bool m_committed = false;
    bool m_direct = false; ///< written through: temp_path() is the destination
};

} // namespace drumbeat::analyzer
