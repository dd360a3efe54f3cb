#pragma once
/// @file query_server.hpp
/// The socket side of `drumbeat-analyze serve`: a ZeroMQ REP socket bound to one endpoint,
/// answering each request with QueryService::handle (docs/SERVICE_PROTOCOL.md §1). REP serves
/// any number of REQ (or DEALER with an empty delimiter) clients, one request at a time, in
/// fair-queued order.
///
/// Transport guards: a message over kMaxMessageBytes (16 MiB) makes ZeroMQ drop that peer's
/// connection (ZMQ_MAXMSGSIZE; no reply is possible); a request over the service's
/// max_request_bytes but under that gets a too_large reply; a multipart request gets a
/// bad_request reply. Binds loopback only (tcp://127.0.0.0/8, localhost, [::1], ipc://,
/// inproc://) unless allow_remote.
#include "drumbeat/analyzer/query_service.hpp"

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <string_view>

namespace drumbeat::analyzer {

/// True for endpoints reachable only from this machine.
[[nodiscard]] bool is_loopback_endpoint(std::string_view endpoint);

struct QueryServerOptions {
    std::string bind = "tcp://127.0.0.1:5557";
    bool allow_remote = false;
    std::chrono::milliseconds poll{100}; ///< how often serve() checks stop()
};

class QueryServer {
public:
    static constexpr std::int64_t kMaxMessageBytes = std::int64_t{16} << 20;

    /// Binds. ConfigError("--bind") for a malformed endpoint or a non-loopback one without
    /// allow_remote; IoError when the bind fails (address in use, ...).
    QueryServer(QueryService& service, QueryServerOptions options);
    ~QueryServer();
    QueryServer(const QueryServer&) = delete;
    QueryServer& operator=(const QueryServer&) = delete;

    /// The bound endpoint, with the port resolved ("tcp://127.0.0.1:*" → "tcp://127.0.0.1:41234").
    [[nodiscard]] const std::string& endpoint() const noexcept { return m_endpoint; }
    /// Serves until stop() or an accepted shutdown request. Returns the requests answered.
    std::uint64_t serve();
    /// Thread-safe; serve() returns within one poll interval.
    void stop() noexcept { m_stop = true; }

private:
    struct Impl;
    QueryService& m_service;
    QueryServerOptions m_options;
    std::unique_ptr<Impl> m_impl;
    std::string m_endpoint;
    std::atomic<bool> m_stop{false};
};

} // namespace drumbeat::analyzer
