#include "drumbeat/analyzer/query_server.hpp"

#include "drumbeat/recorder/reply_socket.hpp"
#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>
#include <vector>

namespace drumbeat::analyzer {

bool is_loopback_endpoint(std::string_view endpoint) {
    return recorder::StreamEndpoint::is_local(endpoint);
}

struct QueryServer::Impl {
    explicit Impl(const std::string& bind)
        : socket(recorder::StreamEndpoint::bind_address(bind), kMaxMessageBytes, bind) {}
    recorder::ReplySocket socket;
};

QueryServer::QueryServer(QueryService& service, QueryServerOptions options)
    : m_service(service), m_options(std::move(options)) {
    const std::string& bind = m_options.bind;
    if (!bind.starts_with("inproc://")) {
        recorder::StreamEndpoint::check_address(bind, true, "--bind");
    }
    recorder::StreamEndpoint::check_bind(bind, m_options.allow_remote, "--bind");
    m_impl = std::make_unique<Impl>(bind);
    m_endpoint = m_impl->socket.endpoint();
}

QueryServer::~QueryServer() = default;

std::uint64_t QueryServer::serve() {
    auto& s = m_impl->socket;
    std::uint64_t answered = 0;
    while (!m_stop.load()) {
        const auto parts = s.receive(m_options.poll);
        if (!parts) {
            continue;
        }
        std::string reply;
        if (parts->size() != 1) {
            reply = QueryService::error_reply(
                "bad_request", fmt::format("request of {} message parts; allowed: exactly one "
                                           "part holding a JSON object",
                                           parts->size()));
        } else {
            reply = m_service.handle(parts->front());
        }
        s.send(reply);
        ++answered;
        if (m_service.shutdown_requested()) {
            break;
        }
    }
    return answered;
}

} // namespace drumbeat::analyzer
