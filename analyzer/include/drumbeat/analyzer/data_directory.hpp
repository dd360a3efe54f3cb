#pragma once
/// @file data_directory.hpp
/// The query service's data directory: run names resolve to files inside it and never outside
/// (docs/SERVICE_PROTOCOL.md §3).
///
/// A name is refused (ServiceError bad_path) when it is empty, longer than 1024 bytes, holds a
/// NUL or a backslash, is absolute ("/etc/passwd"), or has a ".." component ("../x",
/// "a/../../b" — even when it would land back inside). A name that passes is joined to the
/// canonical root and resolved with std::filesystem::canonical, which follows every symlink;
/// the result must lie inside the canonical root (component by component, so "/data2" is not
/// inside "/data"), else bad_path — a symlink that points outside is an escape. A name that does
/// not exist is not_found; a directory or other non-regular file is not_found too.
/// The residual race (a symlink swapped in between this check and the open) needs write access
/// to the data dir, which the service assumes only its operator has.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::analyzer {

struct DataEntry {
    std::string name;        ///< relative to the root, '/'-separated
    std::uintmax_t size = 0; ///< bytes
    double mtime = 0.0;      ///< s since the epoch
};

class DataDirectory {
public:
    /// Throws ConfigError("--data-dir") unless `root` is an existing directory.
    explicit DataDirectory(const std::filesystem::path& root);

    [[nodiscard]] const std::filesystem::path& root() const noexcept { return m_root; }
    /// The canonical path of run `name`; ServiceError (bad_path | not_found) otherwise.
    [[nodiscard]] std::filesystem::path resolve(std::string_view name) const;
    /// The *.h5 files under the root (recursively, symlinks resolving outside skipped), sorted
    /// by name, at most `max_entries` (and `truncated` set when there were more).
    [[nodiscard]] std::vector<DataEntry> list(std::size_t max_entries, bool& truncated) const;
    /// True when `path` (canonical) is the root or below it.
    [[nodiscard]] bool contains(const std::filesystem::path& path) const;

private:
    std::filesystem::path m_root;
};

} // namespace drumbeat::analyzer
