#include "zmq_transport.hpp"

#include <array>
#include <limits>
#include <memory>

namespace drumbeat::recorder::detail {

namespace {

void free_part(void* /*data*/, void* hint) noexcept {
    delete static_cast<schema::WirePart*>(hint);
}

} // namespace

bool send_message(zmq::socket_t& socket, schema::WireMessage& message, bool dont_wait) {
    for (std::size_t k = 0; k < message.size(); ++k) {
        zmq::send_flags flags =
            k + 1 < message.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
        if (dont_wait) {
            flags = flags | zmq::send_flags::dontwait;
        }
        if (k == 0) {
            // The first part (the type name, a few bytes) is copied, so that a send ZeroMQ does
            // not take leaves `message` whole for a retry.
            zmq::message_t first(message[0].data(), message[0].size());
            if (!socket.send(first, flags)) {
                return false;
            }
            continue;
        }
        auto owned = std::make_unique<schema::WirePart>(std::move(message[k]));
        void* data = owned->data();
        const std::size_t size = owned->size();
        zmq::message_t part(data, size, &free_part, owned.get());
        owned.release(); // ZeroMQ owns it now (free_part runs even if the send below fails)
        if (!socket.send(part, flags)) {
            // Cannot happen per ZeroMQ (a message is atomic once its first part is queued).
            throw zmq::error_t();
        }
    }
    message.clear();
    return true;
}

bool receive_message(zmq::socket_t& socket, std::vector<zmq::message_t>& parts,
                     std::chrono::milliseconds timeout) {
    parts.clear();
    std::array<zmq::pollitem_t, 1> items = {{{socket.handle(), 0, ZMQ_POLLIN, 0}}};
    if (zmq::poll(items.data(), items.size(),
                  timeout.count() < 0 ? std::chrono::milliseconds(-1) : timeout) == 0) {
        return false;
    }
    do {
        zmq::message_t part;
        if (!socket.recv(part, zmq::recv_flags::dontwait)) {
            if (parts.empty()) {
                return false; // spurious wake-up
            }
            throw zmq::error_t();
        }
        parts.push_back(std::move(part));
    } while (parts.back().more());
    return true;
}

std::string last_endpoint(zmq::socket_t& socket) {
    return socket.get(zmq::sockopt::last_endpoint);
}

int to_zmq_ms(std::chrono::milliseconds ms) noexcept {
    if (ms.count() < 0) {
        return -1;
    }
    return ms.count() > std::numeric_limits<int>::max() ? std::numeric_limits<int>::max()
                                                        : static_cast<int>(ms.count());
}

} // namespace drumbeat::recorder::detail
