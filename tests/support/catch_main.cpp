#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include "test_paths.hpp"

#include <unistd.h>

namespace drumbeat::test {

std::filesystem::path fresh_temp_dir(const std::string& name) {
    auto dir = std::filesystem::temp_directory_path() /
               ("drumbeat-test-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

} // namespace drumbeat::test
