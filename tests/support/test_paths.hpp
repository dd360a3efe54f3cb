#pragma once
/// Paths for tests: the source tree (scenes, data) and a fresh temporary directory per test.
#include <filesystem>
#include <string>

namespace drumbeat::test {

inline std::filesystem::path source_dir() { return DRUMBEAT_SOURCE_DIR; }

/// A directory unique to this process and name, created empty; removed by the caller or left in
/// the system temp dir for inspection when a test fails.
std::filesystem::path fresh_temp_dir(const std::string& name);

} // namespace drumbeat::test
