// Hidden test cases that tests/scripts/scratch_dirs.cmake runs to check the clean-up of scratch
// folders (tests/support/scratch_dirs.hpp): one passes, one fails on purpose, each prints the
// folder it made. They are hidden ([.]) so that no tier runs them on their own.
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <iostream>

namespace {

std::filesystem::path scratch_with_a_file(const std::string& name) {
    const auto dir = drumbeat::test::fresh_temp_dir(name);
    std::ofstream(dir / "left.txt") << "a file inside the scratch folder\n";
    std::cout << "scratch folder: " << dir.string() << "\n";
    return dir;
}

} // namespace

TEST_CASE("scratch folder of a passing test", "[.scratch-pass]") {
    const auto dir = scratch_with_a_file("scratch-pass");
    CHECK(std::filesystem::exists(dir / "left.txt"));
}

TEST_CASE("scratch folder of a failing test", "[.scratch-fail]") {
    const auto dir = scratch_with_a_file("scratch-fail");
    FAIL("failed on purpose, its scratch folder must be kept");
}

TEST_CASE("scratch folder of a crashing test", "[.scratch-crash]") {
    scratch_with_a_file("scratch-crash");
    std::cout.flush();
    std::abort();
}
