#include "ipc_socket_file.hpp"

#include "drumbeat/schema/error.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>
#include <utility>

namespace drumbeat::recorder::detail {

namespace {

/// What lstat found at a path that is not a socket, for the message.
const char* kind_of(mode_t mode) noexcept {
    if (S_ISREG(mode)) {
        return "a regular file";
    }
    if (S_ISDIR(mode)) {
        return "a folder";
    }
    if (S_ISLNK(mode)) {
        return "a symbolic link";
    }
    if (S_ISFIFO(mode)) {
        return "a named pipe";
    }
    return "a device or other special file";
}

/// Whether a process accepts connections on the unix socket `path`: connected (or its backlog
/// is full: EAGAIN) yes; ECONNREFUSED no (a stale file); otherwise the errno, negated.
int probe_listener(const std::string& path) noexcept {
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    if (path.size() >= sizeof(address.sun_path)) {
        return -ENAMETOOLONG;
    }
    std::memcpy(address.sun_path, path.data(), path.size());
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        return -errno;
    }
    const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
    const int error = rc == 0 ? 0 : errno;
    ::close(fd);
    if (error == 0 || error == EAGAIN || error == EINPROGRESS) {
        return 1;
    }
    return error == ECONNREFUSED ? 0 : -error;
}

} // namespace

IpcSocketFile::IpcSocketFile(std::string_view address, const std::string& context) {
    constexpr std::string_view kIpc = "ipc://";
    if (!address.starts_with(kIpc)) {
        return;
    }
    const std::string path(address.substr(kIpc.size()));
    if (path.empty() || path == "*" || path.starts_with("@")) {
        return;
    }
    const auto refuse = [&](const std::string& why) {
        throw IoError(fmt::format("{}: {}", context, why));
    };
    namespace fs = std::filesystem;
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0) {
        if (!S_ISSOCK(st.st_mode)) {
            refuse(fmt::format("{} exists and is {}, not a socket; it is never replaced: remove "
                               "it or choose a path that does not exist",
                               path, kind_of(st.st_mode)));
        }
        const int listener = probe_listener(path);
        if (listener > 0) {
            refuse(fmt::format("a process is already listening on {} (address in use)", path));
        }
        if (listener < 0) {
            refuse(fmt::format("{} is a socket whose use cannot be told ({}); remove it or choose "
                               "another path",
                               path, std::strerror(-listener)));
        }
        // A stale socket (nobody listens: its process was killed): libzmq replaces it.
    } else if (errno == ENOENT || errno == ENOTDIR) {
        const fs::path folder =
            fs::path(path).has_parent_path() ? fs::path(path).parent_path() : fs::path(".");
        std::error_code ec;
        if (!fs::exists(folder, ec)) {
            refuse(fmt::format("the folder {} does not exist", folder.string()));
        }
        if (!fs::is_directory(folder, ec)) {
            refuse(fmt::format("{} is not a folder", folder.string()));
        }
    }
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec);
    m_path = ec ? path : absolute.string();
}

IpcSocketFile::IpcSocketFile(IpcSocketFile&& other) noexcept
    : m_path(std::exchange(other.m_path, {})), m_bound(std::exchange(other.m_bound, false)),
      m_device(other.m_device), m_inode(other.m_inode) {}

IpcSocketFile& IpcSocketFile::operator=(IpcSocketFile&& other) noexcept {
    if (this != &other) {
        remove();
        m_path = std::exchange(other.m_path, {});
        m_bound = std::exchange(other.m_bound, false);
        m_device = other.m_device;
        m_inode = other.m_inode;
    }
    return *this;
}

IpcSocketFile::~IpcSocketFile() {
    remove();
}

void IpcSocketFile::bound() noexcept {
    struct stat st {};
    if (m_path.empty() || ::lstat(m_path.c_str(), &st) != 0 || !S_ISSOCK(st.st_mode)) {
        return;
    }
    m_bound = true;
    m_device = st.st_dev;
    m_inode = st.st_ino;
}

void IpcSocketFile::remove() noexcept {
    if (!m_bound) {
        return;
    }
    m_bound = false;
    struct stat st {};
    if (::lstat(m_path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode) && st.st_dev == m_device &&
        st.st_ino == m_inode) {
        ::unlink(m_path.c_str());
    }
}

} // namespace drumbeat::recorder::detail
