#include "drumbeat/analyzer/query_server.hpp"

#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>
#include <vector>
#include <zmq.hpp>

namespace drumbeat::analyzer {

bool is_loopback_endpoint(std::string_view endpoint) {
    return recorder::StreamEndpoint::is_local(endpoint);
}

struct QueryServer::Impl {
    zmq::context_t context{1};
    zmq::socket_t socket{context, zmq::socket_type::rep};
};

QueryServer::QueryServer(QueryService& service, QueryServerOptions options)
    : m_service(service), m_options(std::move(options)), m_impl(std::make_unique<Impl>()) {
    const std::string& bind = m_options.bind;
    if (!bind.starts_with("inproc://")) {
        recorder::StreamEndpoint::check_address(bind, true, "--bind");
    }
    recorder::StreamEndpoint::check_bind(bind, m_options.allow_remote, "--bind");
    auto& s = m_impl->socket;
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::maxmsgsize, kMaxMessageBytes);
    if (bind.starts_with("tcp://[")) {
        s.set(zmq::sockopt::ipv6, 1);
    }
    try {
        s.bind(recorder::StreamEndpoint::bind_address(bind));
    } catch (const zmq::error_t& e) {
        throw IoError(fmt::format("cannot bind '{}': {}", bind, e.what()));
    }
    m_endpoint = s.get(zmq::sockopt::last_endpoint);
}

QueryServer::~QueryServer() = default;

std::uint64_t QueryServer::serve() {
    auto& s = m_impl->socket;
    std::uint64_t answered = 0;
    std::vector<zmq::message_t> parts;
    while (!m_stop.load()) {
        zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
        try {
            zmq::poll(&item, 1, m_options.poll);
        } catch (const zmq::error_t& e) {
            if (e.num() == EINTR) {
                continue;
            }
            throw;
        }
        if ((item.revents & ZMQ_POLLIN) == 0) {
            continue;
        }
        parts.clear();
        do {
            zmq::message_t part;
            if (!s.recv(part, zmq::recv_flags::dontwait)) {
                break;
            }
            parts.push_back(std::move(part));
        } while (s.get(zmq::sockopt::rcvmore));
        if (parts.empty()) {
            continue;
        }
        std::string reply;
        if (parts.size() != 1) {
            reply = QueryService::error_reply(
                "bad_request", fmt::format("request of {} message parts; allowed: exactly one "
                                           "part holding a JSON object",
                                           parts.size()));
        } else {
            reply = m_service.handle(
                std::string_view(static_cast<const char*>(parts[0].data()), parts[0].size()));
        }
        s.send(zmq::buffer(reply), zmq::send_flags::none);
        ++answered;
        if (m_service.shutdown_requested()) {
            break;
        }
    }
    return answered;
}

} // namespace drumbeat::analyzer
