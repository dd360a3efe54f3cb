#pragma once
/// @file reply_socket.hpp
/// A bound request/reply endpoint (a ZeroMQ REP socket) for a service that answers one request
/// at a time: any number of REQ (or DEALER with an empty delimiter) clients, fair-queued. Keeps
/// ZeroMQ inside the recorder; the analyzer's query service (drumbeat-analyze serve) uses it.
///
///   recorder::ReplySocket rep("tcp://127.0.0.1:*", 16 << 20);
///   while (auto request = rep.receive(std::chrono::milliseconds(100))) { rep.send(answer); }
///
/// A message over `max_message_bytes` makes ZeroMQ drop that peer's connection (ZMQ_MAXMSGSIZE;
/// no reply is possible). Not thread-safe: one thread receives and replies.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::recorder {

class ReplySocket {
public:
    /// Binds `address` as given (the caller checks it: StreamEndpoint::check_bind and
    /// bind_address). IoError "cannot bind 'SHOWN': why" when the bind fails, SHOWN being the
    /// address as the user wrote it (default: `address`).
    ReplySocket(const std::string& address, std::int64_t max_message_bytes,
                const std::string& shown = "");
    ~ReplySocket();
    ReplySocket(const ReplySocket&) = delete;
    ReplySocket& operator=(const ReplySocket&) = delete;

    /// The address bound (ZMQ_LAST_ENDPOINT: tcp://127.0.0.1:* becomes the chosen port).
    [[nodiscard]] std::string endpoint() const;
    /// The parts of the next request if one arrives within `timeout`; nullopt on timeout or when
    /// a signal interrupted the wait. After a request, send() must answer it before the next.
    [[nodiscard]] std::optional<std::vector<std::string>>
    receive(std::chrono::milliseconds timeout);
    /// Sends the reply to the last request.
    void send(const std::string& reply);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace drumbeat::recorder
