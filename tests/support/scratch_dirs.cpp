#include "scratch_dirs.hpp"

#include <algorithm>
#include <cstdlib>
#include <system_error>

namespace drumbeat::test {

namespace {

void add_once(std::vector<std::filesystem::path>& dirs, const std::filesystem::path& dir) {
    if (std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) {
        dirs.push_back(dir);
    }
}

} // namespace

ScratchDirs& ScratchDirs::instance() {
    static ScratchDirs dirs;
    return dirs;
}

void ScratchDirs::add(const std::filesystem::path& dir) {
    const std::lock_guard lock(m_mutex);
    add_once(m_dirs, dir);
}

void ScratchDirs::add_shared(const std::filesystem::path& dir) {
    const std::lock_guard lock(m_mutex);
    add_once(m_shared, dir);
}

std::vector<std::filesystem::path> ScratchDirs::finish_test_case(const std::string& name,
                                                                 bool failed, std::ostream& out) {
    std::vector<std::filesystem::path> dirs;
    {
        const std::lock_guard lock(m_mutex);
        dirs.swap(m_dirs);
    }
    return settle(std::move(dirs), "test '" + name + "'", failed, out);
}

std::vector<std::filesystem::path> ScratchDirs::finish_run(bool failed, std::ostream& out) {
    std::vector<std::filesystem::path> dirs;
    {
        const std::lock_guard lock(m_mutex);
        dirs.swap(m_shared);
        for (const auto& dir : m_dirs) {
            add_once(dirs, dir);
        }
        m_dirs.clear();
    }
    return settle(std::move(dirs), "test run", failed, out);
}

std::vector<std::filesystem::path> ScratchDirs::settle(std::vector<std::filesystem::path> dirs,
                                                       const std::string& owner, bool failed,
                                                       std::ostream& out) {
    if (failed || keep()) {
        for (const auto& dir : dirs) {
            out << "drumbeat-test: kept the scratch folder of the "
                << (failed ? "failed" : "passed") << " " << owner << ": " << dir.string() << "\n";
        }
        out.flush();
        return dirs;
    }
    for (const auto& dir : dirs) {
        std::error_code ec; // a folder the test removed itself is no error
        std::filesystem::remove_all(dir, ec);
        if (ec) {
            out << "drumbeat-test: could not remove the scratch folder " << dir.string() << ": "
                << ec.message() << "\n";
        }
    }
    return {};
}

bool ScratchDirs::keep() {
    const char* value = std::getenv("DRUMBEAT_KEEP_TEST_FILES");
    return value != nullptr && *value != '\0' && std::string(value) != "0";
}

} // namespace drumbeat::test
