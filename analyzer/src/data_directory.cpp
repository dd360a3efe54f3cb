#include "drumbeat/analyzer/data_directory.hpp"

#include "drumbeat/analyzer/service_error.hpp"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <system_error>

namespace drumbeat::analyzer {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxNameBytes = 1024;

[[noreturn]] void reject(std::string_view name, const std::string& why) {
    throw ServiceError(ServiceErrorCode::bad_path,
                       fmt::format("run '{}': {}; allowed: a relative name inside the data "
                                   "directory, without '..'",
                                   printable(name), why));
}

double mtime_of(const fs::path& p) {
    std::error_code ec;
    const auto t = fs::last_write_time(p, ec);
    if (ec) {
        return 0.0;
    }
    const auto sys = std::chrono::file_clock::to_sys(t);
    return std::chrono::duration<double>(sys.time_since_epoch()).count();
}

} // namespace

DataDirectory::DataDirectory(const fs::path& root) {
    std::error_code ec;
    m_root = fs::canonical(root, ec);
    if (ec || !fs::is_directory(m_root, ec)) {
        throw ConfigError("--data-dir",
                          fmt::format("'{}' is not an existing directory; allowed: a directory "
                                      "holding run files",
                                      root.string()));
    }
}

bool DataDirectory::contains(const fs::path& path) const {
    auto r = m_root.begin();
    auto p = path.begin();
    for (; r != m_root.end(); ++r, ++p) {
        if (p == path.end() || *p != *r) {
            return false;
        }
    }
    return true;
}

fs::path DataDirectory::resolve(std::string_view name) const {
    if (name.empty()) {
        reject(name, "empty name");
    }
    if (name.size() > kMaxNameBytes) {
        reject(name, fmt::format("name of {} bytes (at most {})", name.size(), kMaxNameBytes));
    }
    if (name.find('\0') != std::string_view::npos || name.find('\\') != std::string_view::npos) {
        reject(name, "NUL or backslash in the name");
    }
    const fs::path rel(name);
    if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory()) {
        reject(name, "absolute path");
    }
    for (const auto& part : rel) {
        if (part == "..") {
            reject(name, "'..' component");
        }
    }
    const fs::path joined = m_root / rel;
    std::error_code ec;
    // Lexically inside; now follow every symlink (weakly, so a dangling name is still judged).
    const fs::path weak = fs::weakly_canonical(joined, ec);
    if (ec || !contains(weak)) {
        reject(name, "resolves outside the data directory");
    }
    if (!fs::exists(joined, ec)) {
        throw ServiceError(ServiceErrorCode::not_found,
                           fmt::format("run '{}' not found in the data directory", name));
    }
    const fs::path real = fs::canonical(joined, ec);
    if (ec || !contains(real)) {
        reject(name, "resolves outside the data directory (symlink)");
    }
    if (!fs::is_regular_file(real, ec)) {
        throw ServiceError(ServiceErrorCode::not_found,
                           fmt::format("run '{}' is not a regular file", name));
    }
    return real;
}

std::vector<DataEntry> DataDirectory::list(std::size_t max_entries, bool& truncated) const {
    truncated = false;
    std::vector<DataEntry> out;
    std::error_code ec;
    fs::recursive_directory_iterator it(m_root, fs::directory_options::skip_permission_denied, ec);
    const fs::recursive_directory_iterator end;
    std::size_t visited = 0;
    for (; !ec && it != end; it.increment(ec)) {
        if (++visited > 100'000 || it.depth() > 8) { // bounded walk
            truncated = true;
            break;
        }
        const fs::path& p = it->path();
        if (p.extension() != ".h5") {
            continue;
        }
        std::error_code e2;
        const fs::path real = fs::canonical(p, e2);
        if (e2 || !contains(real) || !fs::is_regular_file(real, e2)) {
            continue;
        }
        if (out.size() == max_entries) {
            truncated = true;
            break;
        }
        out.push_back({p.lexically_relative(m_root).generic_string(), fs::file_size(real, e2),
                       mtime_of(real)});
    }
    std::sort(out.begin(), out.end(),
              [](const DataEntry& a, const DataEntry& b) { return a.name < b.name; });
    return out;
}

} // namespace drumbeat::analyzer
