// FileSink on a "full disk": a forked child limits its file size (RLIMIT_FSIZE, SIGXFSZ
// ignored, so write() fails with EFBIG like ENOSPC on a full disk) after begin_run, then writes
// far more than fits. The writer thread's error must reach the producer as IoError (at a later
// write or at end_run), and the file must not be marked complete. A tmpfs of 1 MiB (root only)
// is exercised by tests/scripts/recorder_crash.cmake.
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "synthetic_run.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <csignal>
#include <cstring>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace drumbeat;

namespace {

enum ChildResult : int {
    io_error_named = 10, ///< IoError naming the file: what we want
    io_error_other = 11, ///< IoError without the path in its message
    no_error = 12,
    other_error = 13,
};

/// In the child: write 2 M events (~85 MB on disk) into a file limited to 3 MiB.
[[noreturn]] void child(const std::filesystem::path& path) {
    int result = no_error;
    try {
        recorder::FileSink sink(path);
        sink.begin_run(test::synthetic_meta(3, 8));
        std::signal(SIGXFSZ, SIG_IGN);
        rlimit limit{3u << 20, 3u << 20};
        ::setrlimit(RLIMIT_FSIZE, &limit);
        bool in_end_run = false;
        try {
            for (std::uint64_t b = 0; b < 500; ++b) {
                sink.write_events(test::synthetic_batch(3, b * 4096, 4096, false, 8));
            }
            in_end_run = true;
            sink.end_run({});
        } catch (const IoError& e) {
            result =
                std::strstr(e.what(), path.c_str()) != nullptr ? io_error_named : io_error_other;
            if (!in_end_run) { // every later call reports it too, end_run included
                try {
                    sink.end_run({});
                    result = no_error;
                } catch (const IoError&) {
                }
            }
        }
    } catch (...) {
        result = other_error;
    }
    std::_Exit(result);
}

} // namespace

TEST_CASE("FileSink: a write error on the writer thread is an IoError, never a complete file",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("file-sink-full");
    const auto path = dir / "run.h5";
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        child(path);
    }
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == io_error_named);
    // The file may or may not open (the size limit can cut its metadata); if it opens, it must
    // say incomplete.
    bool opened = false;
    bool complete = false;
    try {
        const auto reader = schema::RunFileReader::open(path);
        opened = true;
        complete = reader.complete();
    } catch (const Error&) {
    }
    CAPTURE(opened);
    CHECK_FALSE(complete);
    std::filesystem::remove_all(dir);
}
