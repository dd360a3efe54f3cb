#include "drumbeat/analyzer/query_server.hpp"

#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>
#include <vector>
#include <zmq.hpp>

namespace drumbeat::analyzer {

bool is_loopback_endpoint(std::string_view endpoint) {
    if (endpoint.starts_with("ipc://") || endpoint.starts_with("inproc://")) {
        return true;
    }
    if (!endpoint.starts_with("tcp://")) {
        return false;
    }
    const std::string_view rest = endpoint.substr(6);
    std::string_view host;
    if (rest.starts_with("[")) {
        const auto close = rest.find(']');
        if (close == std::string_view::npos) {
            return false;
        }
        host = rest.substr(1, close - 1);
        return host == "::1" && rest.substr(close + 1).starts_with(":");
    }
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos) {
        return false;
    }
    host = rest.substr(0, colon);
    if (host == "localhost") {
        return true;
    }
    // 127.a.b.c with decimal octets.
    if (!host.starts_with("127.")) {
        return false;
    }
    int dots = 0;
    for (const char c : host) {
        if (c == '.') {
            ++dots;
        } else if (c < '0' || c > '9') {
            return false;
        }
    }
    return dots == 3;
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
    if (!m_options.allow_remote && !is_loopback_endpoint(bind)) {
        throw ConfigError("--bind", fmt::format("'{}' is reachable from other machines; allowed: "
                                                "tcp://127.0.0.1:PORT, tcp://localhost:PORT, "
                                                "tcp://[::1]:PORT, ipc://PATH — or pass "
                                                "--allow-remote",
                                                bind));
    }
    auto& s = m_impl->socket;
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::maxmsgsize, kMaxMessageBytes);
    if (bind.starts_with("tcp://[")) {
        s.set(zmq::sockopt::ipv6, 1);
    }
    try {
        s.bind(bind);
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
