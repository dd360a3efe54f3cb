#include "drumbeat/recorder/reply_socket.hpp"

#include "drumbeat/schema/error.hpp"
#include "ipc_socket_file.hpp"
#include "zmq_transport.hpp"

#include <fmt/format.h>

namespace drumbeat::recorder {

struct ReplySocket::Impl {
    detail::IpcSocketFile ipc_file; // on ipc://PATH: removed after the socket closes (last)
    zmq::context_t context{1};
    zmq::socket_t socket{context, zmq::socket_type::rep};
};

ReplySocket::ReplySocket(const std::string& address, std::int64_t max_message_bytes,
                         const std::string& shown)
    : m_impl(std::make_unique<Impl>()) {
    auto& s = m_impl->socket;
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::maxmsgsize, max_message_bytes);
    if (address.starts_with("tcp://[")) {
        s.set(zmq::sockopt::ipv6, 1);
    }
    const std::string context = fmt::format("cannot bind '{}'", shown.empty() ? address : shown);
    m_impl->ipc_file = detail::IpcSocketFile(address, context);
    try {
        s.bind(address);
    } catch (const zmq::error_t& e) {
        throw IoError(fmt::format("{}: {}", context, e.what()));
    }
    m_impl->ipc_file.bound();
}

ReplySocket::~ReplySocket() = default;

std::string ReplySocket::endpoint() const {
    return detail::last_endpoint(m_impl->socket);
}

std::optional<std::vector<std::string>> ReplySocket::receive(std::chrono::milliseconds timeout) {
    auto& s = m_impl->socket;
    zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
    try {
        zmq::poll(&item, 1, timeout);
    } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) {
            return std::nullopt;
        }
        throw;
    }
    if ((item.revents & ZMQ_POLLIN) == 0) {
        return std::nullopt;
    }
    std::vector<std::string> parts;
    do {
        zmq::message_t part;
        if (!s.recv(part, zmq::recv_flags::dontwait)) {
            break;
        }
        parts.emplace_back(static_cast<const char*>(part.data()), part.size());
    } while (s.get(zmq::sockopt::rcvmore));
    if (parts.empty()) {
        return std::nullopt;
    }
    return parts;
}

void ReplySocket::send(const std::string& reply) {
    m_impl->socket.send(zmq::buffer(reply), zmq::send_flags::none);
}

} // namespace drumbeat::recorder
