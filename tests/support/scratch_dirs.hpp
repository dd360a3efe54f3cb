#pragma once
/// The scratch folders the tests make (fresh_temp_dir, shared_temp_dir): a folder of a test case
/// is removed when that test case passes, a folder shared by the test cases of the process when
/// the run ends with every test case passed. The folders of a failure are kept and named on
/// stderr so the failure can be looked at; DRUMBEAT_KEEP_TEST_FILES=1 (any value but empty or
/// 0) keeps every folder.
#include <filesystem>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

namespace drumbeat::test {

class ScratchDirs {
public:
    /// The one registry of the test process.
    static ScratchDirs& instance();

    /// Records a folder of the running test case (once, however often it is asked for).
    void add(const std::filesystem::path& dir);
    /// Records a folder shared by the test cases of this process.
    void add_shared(const std::filesystem::path& dir);

    /// The test case `name` ended: its folders are removed if it passed (and keep() is false),
    /// otherwise kept and listed on `out`. Returns the folders kept.
    std::vector<std::filesystem::path> finish_test_case(const std::string& name, bool failed,
                                                        std::ostream& out);
    /// The run ended: the same for the shared folders (and any not settled by a test case).
    std::vector<std::filesystem::path> finish_run(bool failed, std::ostream& out);

    /// True when DRUMBEAT_KEEP_TEST_FILES asks to keep every folder.
    static bool keep();

private:
    static std::vector<std::filesystem::path> settle(std::vector<std::filesystem::path> dirs,
                                                     const std::string& owner, bool failed,
                                                     std::ostream& out);

    std::mutex m_mutex;
    std::vector<std::filesystem::path> m_dirs;
    std::vector<std::filesystem::path> m_shared;
};

} // namespace drumbeat::test
