#include "h5_file_open.hpp"

#include "drumbeat/schema/error.hpp"

#include <cerrno>
#include <cstdio>
#include <fcntl.h>
#include <fmt/format.h>
#include <optional>
#include <sys/file.h>
#include <unistd.h>

namespace drumbeat::schema {

namespace {

/// The sizes in HDF5's "truncated file: eof = N, sblock->base_addr = 0, stored_eof = M".
std::optional<std::pair<unsigned long long, unsigned long long>>
truncated_sizes(const std::string& detail) {
    const auto at = detail.find("truncated file: eof = ");
    const auto stored = detail.find("stored_eof = ");
    if (at == std::string::npos || stored == std::string::npos) {
        return std::nullopt;
    }
    unsigned long long eof = 0;
    unsigned long long stored_eof = 0;
    if (std::sscanf(detail.c_str() + at, "truncated file: eof = %llu", &eof) != 1 ||
        std::sscanf(detail.c_str() + stored, "stored_eof = %llu", &stored_eof) != 1) {
        return std::nullopt;
    }
    return std::pair{eof, stored_eof};
}

} // namespace

bool h5_file_locked_elsewhere(const std::filesystem::path& path, unsigned flags) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) {
        return false;
    }
    const int kind = (flags & H5F_ACC_RDWR) != 0 ? LOCK_EX : LOCK_SH;
    const bool held = ::flock(fd, kind | LOCK_NB) != 0 && errno == EWOULDBLOCK;
    ::close(fd); // releases the lock just taken, if it was
    return held;
}

H5Handle h5_open_file(const std::filesystem::path& path, unsigned flags, hid_t fapl,
                      const char* operation, const std::string& where) {
    const hid_t id = H5Fopen(path.c_str(), flags, fapl);
    if (id < 0 && h5_file_locked_elsewhere(path, flags)) {
        h5_error_detail(); // clears HDF5's stack
        const bool write = (flags & H5F_ACC_RDWR) != 0;
        throw IoError(fmt::format(
            "the run file {} is open {}in another process ({}; HDF5's file lock is held): wait "
            "until it is closed{}",
            path.string(), write ? "" : "for writing ",
            write ? "a run writing it, or a reader" : "a run in progress",
            write ? ", or stop that process first"
                  : ", follow the run on its live stream (drumbeat-analyze live), or read it "
                    "now with HDF5_USE_FILE_LOCKING=FALSE in the environment at your own risk "
                    "(a file being written may read inconsistent)"));
    }
    if (id < 0) {
        const std::string detail = h5_error_detail();
        if (const auto sizes = truncated_sizes(detail)) {
            throw IoError(fmt::format(
                "the run file {} is truncated: it has {} bytes, HDF5's superblock records {} (an "
                "interrupted copy or download, or a disk that filled up); copy it again whole",
                path.string(), sizes->first, sizes->second));
        }
        throw IoError(fmt::format("HDF5 {} failed ({}){}{}", operation, where,
                                  detail.empty() ? "" : ": ", detail));
    }
    return H5Handle(id, H5Fclose, operation, where);
}

} // namespace drumbeat::schema
