#define CATCH_CONFIG_MAIN
#include "scratch_dirs.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <iostream>
#include <unistd.h>

namespace drumbeat::test {

namespace {

std::filesystem::path make_temp_dir(const std::string& name) {
    auto dir = std::filesystem::temp_directory_path() /
               ("drumbeat-test-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

/// Removes the scratch folders of each test case that passed, keeps (and names) those of one
/// that failed. Catch2 reports a fatal signal as the end of a failed test case and run too.
class ScratchDirListener : public Catch::TestEventListenerBase {
public:
    using TestEventListenerBase::TestEventListenerBase;

    void testCaseEnded(const Catch::TestCaseStats& stats) override {
        ScratchDirs::instance().finish_test_case(stats.testInfo.name,
                                                 stats.totals.assertions.failed > 0, std::cerr);
    }

    void testRunEnded(const Catch::TestRunStats& stats) override {
        ScratchDirs::instance().finish_run(stats.totals.assertions.failed > 0, std::cerr);
    }
};

} // namespace

std::filesystem::path fresh_temp_dir(const std::string& name) {
    auto dir = make_temp_dir(name);
    ScratchDirs::instance().add(dir);
    return dir;
}

std::filesystem::path shared_temp_dir(const std::string& name) {
    auto dir = make_temp_dir(name);
    ScratchDirs::instance().add_shared(dir);
    return dir;
}

CATCH_REGISTER_LISTENER(ScratchDirListener)

} // namespace drumbeat::test
