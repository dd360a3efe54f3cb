#pragma once
/// Paths for tests: the source tree (scenes, data) and fresh temporary directories.
#include <filesystem>
#include <string>

namespace drumbeat::test {

inline std::filesystem::path source_dir() {
    return DRUMBEAT_SOURCE_DIR;
}

/// A directory unique to this process and name, created empty in the system temp dir. It is
/// removed when the test case that asked for it passes, kept (and its path printed on stderr)
/// when that test case fails, and always kept with DRUMBEAT_KEEP_TEST_FILES=1 (scratch_dirs.hpp).
std::filesystem::path fresh_temp_dir(const std::string& name);

/// The same for a directory the test cases of the process share (a fixture made once, held in a
/// function-local static): removed when the run ends with every test case passed.
std::filesystem::path shared_temp_dir(const std::string& name);

} // namespace drumbeat::test
