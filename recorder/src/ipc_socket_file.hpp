#pragma once
/// @file ipc_socket_file.hpp
/// The file of an ipc:// socket that drumbeat binds (StreamReceiver pull_bind, StreamSink pub:,
/// ReplySocket; docs/RECORDER_STREAMS.md "ipc socket files"). libzmq 4.3 unlinks whatever is at
/// the path when it binds (a regular file, a folder's entry, another process's live socket) and
/// leaves its own socket file behind when the socket closes. So every binder holds one of these:
///
///   IpcSocketFile file(address, "stream receiver: cannot bind 'ipc:///run/x.ipc'");  // checks
///   socket.bind(address);
///   file.bound();   // the file is ours: its device and inode are noted
///   ...
///   socket.close();
///   file.remove();  // (also the destructor) unlinks it if it still is the file we bound
///
/// The check before the bind refuses (IoError "CONTEXT: why"): a path that exists and is not a
/// socket (a file, a folder, a link: never replaced), a socket some process (this one included)
/// accepts connections on (in use), and a path whose folder does not exist. A socket nobody listens
/// on (left by a process that was killed) is replaced, as libzmq does. remove() leaves alone a file
/// that took the path after the bind (another process bound it since): only the same device and
/// inode go.
///
/// Addresses other than ipc://PATH do nothing: tcp://, inproc://, ipc://* (libzmq's own
/// temporary file, which it removes) and ipc://@NAME (Linux abstract namespace: no file).
/// A relative PATH is taken from the working directory at construction.
#include <string>
#include <string_view>
#include <sys/types.h>

namespace drumbeat::recorder::detail {

class IpcSocketFile {
public:
    IpcSocketFile() = default;
    /// Checks `address` before a bind; `context` begins the message of the IoError thrown.
    IpcSocketFile(std::string_view address, const std::string& context);
    IpcSocketFile(IpcSocketFile&& other) noexcept;
    IpcSocketFile& operator=(IpcSocketFile&& other) noexcept;
    IpcSocketFile(const IpcSocketFile&) = delete;
    IpcSocketFile& operator=(const IpcSocketFile&) = delete;
    ~IpcSocketFile();

    /// After a successful bind: notes the device and inode of the socket file now at the path.
    void bound() noexcept;
    /// Unlinks the path if it still is the socket file bound; afterwards does nothing.
    void remove() noexcept;

private:
    std::string m_path; ///< absolute; empty: no file to look after
    bool m_bound = false;
    dev_t m_device = 0;
    ino_t m_inode = 0;
};

} // namespace drumbeat::recorder::detail
