// RunFileWriter on a full disk, made with RLIMIT_FSIZE in a forked child (SIGXFSZ ignored, so
// write() fails with EFBIG as with ENOSPC):
// - HDF5's I/O error descriptions embed ctime(), which ends in a newline ("file write failed: time
//   = Fri Dec 18 13:41:01 2026\n, filename = ..."): the IoError must still be one line;
// - the file left must open, say incomplete and hold exactly the rows of the last flush that
//   succeeded (closing it normally wrote metadata pointing past the end of the disk: "truncated
//   file"), and every later call must refuse.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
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
    clear_line = 10, ///< IoError on one line, naming the file: what we want
    two_lines = 11,  ///< IoError with a line break
    unnamed = 12,    ///< IoError without the file's path
    no_error = 13,   ///< everything fitted (the limit did not bite)
    other_error = 14 ///< some other exception
};

[[noreturn]] void child(const std::filesystem::path& path) {
    int result = no_error;
    try {
        auto writer = schema::RunFileWriter::create(path, test::synthetic_meta(2, 8));
        std::signal(SIGXFSZ, SIG_IGN);
        rlimit limit{1u << 20, 1u << 20};
        ::setrlimit(RLIMIT_FSIZE, &limit);
        try {
            for (std::uint64_t b = 0; b < 200; ++b) {
                writer.append_events(test::synthetic_batch(2, b * 4096, 4096, false, 8));
                writer.flush();
            }
        } catch (const IoError& e) {
            const char* text = e.what();
            result = std::strpbrk(text, "\n\r") != nullptr        ? two_lines
                     : std::strstr(text, path.c_str()) == nullptr ? unnamed
                                                                  : clear_line;
        }
    } catch (...) {
        result = other_error;
    }
    std::_Exit(result); // HDF5's atexit handler may crash on a file whose close failed
}

} // namespace

TEST_CASE("HDF5 write error (full disk): the IoError is one line naming the file", "[unit]") {
    const auto path = test::fresh_temp_dir("h5_error_text") / "run.h5";
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        child(path);
    }
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == clear_line);
}

namespace {

enum FlushedResult : int {
    flushed_prefix =
        20,             ///< opens, incomplete, exactly the last flush's events, later calls refused
    not_refused = 21,   ///< a call after the error did not throw IoError
    wrong_count = 22,   ///< opens, but not with the last flush's events (or marked complete)
    does_not_open = 23, ///< the file does not open
    limit_missed = 24   ///< no error: the limit did not bite
};

[[noreturn]] void flushed_child(const std::filesystem::path& path) {
    std::uint64_t flushed = 0;
    bool failed = false;
    bool refused = false;
    {
        auto writer = schema::RunFileWriter::create(path, test::synthetic_meta(4, 8));
        std::signal(SIGXFSZ, SIG_IGN);
        rlimit limit{3u << 20, 3u << 20};
        ::setrlimit(RLIMIT_FSIZE, &limit);
        try {
            for (std::uint64_t b = 0; b < 400; ++b) {
                writer.append_events(test::synthetic_batch(4, b * 1000, 1000, false, 8));
                if (b % 7 == 6) {
                    writer.flush();
                    flushed = writer.event_count();
                }
            }
        } catch (const IoError&) {
            failed = true;
            try {
                writer.append_events(test::synthetic_batch(4, 400000, 10, false, 8));
            } catch (const IoError&) {
                refused = true;
            }
        }
        // Destroyed here, as after any error: its destructor must not damage the file.
    }
    rlimit none{RLIM_INFINITY, RLIM_INFINITY};
    ::setrlimit(RLIMIT_FSIZE, &none);
    int result = limit_missed;
    if (failed) {
        try {
            const auto reader = schema::RunFileReader::open(path);
            result = !refused                                               ? not_refused
                     : reader.complete() || reader.event_count() != flushed ? wrong_count
                                                                            : flushed_prefix;
        } catch (const Error&) {
            result = does_not_open;
        }
    }
    std::_Exit(result);
}

} // namespace

TEST_CASE("Run file on a full disk keeps exactly its last flush", "[unit]") {
    const auto path = test::fresh_temp_dir("full_disk_prefix") / "run.h5";
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        flushed_child(path);
    }
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == flushed_prefix);
}
