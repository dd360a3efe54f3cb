#include "drumbeat/recorder/stream_receiver.hpp"

#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "ipc_socket_file.hpp"
#include "zmq_transport.hpp"

#include <algorithm>
#include <cstdio>

namespace drumbeat::recorder {

namespace {

/// Largest part a valid message can hold under `limits` (+ slack), for ZMQ_MAXMSGSIZE.
std::int64_t largest_part(const schema::WireLimits& l) {
    const std::uint64_t events = l.max_events * 12;   // position column
    const std::uint64_t frame = l.max_particles * 12; // position / velocity
    const std::uint64_t hello = l.max_hello_bytes;
    const std::uint64_t most =
        std::max({events, frame, hello, l.max_reason_bytes, std::uint64_t{64}});
    const std::uint64_t cap = std::uint64_t{1} << 62;
    return static_cast<std::int64_t>(std::min(most + 1024, cap));
}

} // namespace

struct StreamReceiver::Impl {
    using Clock = std::chrono::steady_clock;

    StreamReceiverOptions options;
    schema::WireDecoder decoder;
    detail::IpcSocketFile ipc_file; // pull_bind on ipc://PATH: removed after the socket closes
    zmq::context_t context{1};
    zmq::socket_t socket;
    zmq::socket_t monitor; // sub_connect only: ZMQ_EVENT_CONNECTED of `socket` (wait_connected)
    bool connected = false;
    std::string bound;
    StreamReceiverStats stats;
    schema::WireSequenceTracker tracker;
    std::uint64_t last_gap = 0;
    std::vector<zmq::message_t> parts;
    std::vector<schema::WirePartView> views;
    Clock::time_point last_log{};
    bool logged_once = false;
    std::uint64_t unlogged = 0;

    explicit Impl(StreamReceiverOptions o) : options(std::move(o)), decoder(options.limits) {
        const bool pull = options.mode == ReceiveMode::pull_bind;
        StreamEndpoint::check_address(options.endpoint, pull, "stream receiver endpoint");
        if (pull) {
            StreamEndpoint::check_bind(options.endpoint, options.allow_remote,
                                       "stream receiver endpoint");
        }
        if (options.high_water_mark <= 0) {
            throw ConfigError("", "stream receiver option high_water_mark = " +
                                      std::to_string(options.high_water_mark) +
                                      "; allowed: > 0 messages");
        }
        try {
            socket = zmq::socket_t(context, pull ? zmq::socket_type::pull : zmq::socket_type::sub);
            socket.set(zmq::sockopt::rcvhwm, options.high_water_mark);
            socket.set(zmq::sockopt::linger, 0);
            socket.set(zmq::sockopt::maxmsgsize, largest_part(options.limits));
            if (options.endpoint.starts_with("tcp://[")) {
                socket.set(zmq::sockopt::ipv6, 1);
            }
            if (pull) {
                ipc_file = detail::IpcSocketFile(
                    options.endpoint, "stream receiver: cannot bind '" + options.endpoint + "'");
                socket.bind(StreamEndpoint::bind_address(options.endpoint));
                ipc_file.bound();
            } else {
                if (options.subscriptions.empty()) {
                    socket.set(zmq::sockopt::subscribe, "");
                }
                for (const auto& type : options.subscriptions) {
                    if (!schema::wire_type_from_name(type)) {
                        throw ConfigError("", "stream receiver subscription '" + type +
                                                  "'; allowed: hello, events, frame, ledger, bye");
                    }
                    socket.set(zmq::sockopt::subscribe, type);
                }
                constexpr const char* kMonitor = "inproc://drumbeat-stream-receiver-monitor";
                if (zmq_socket_monitor(socket.handle(), kMonitor, ZMQ_EVENT_CONNECTED) != 0) {
                    throw zmq::error_t();
                }
                monitor = zmq::socket_t(context, zmq::socket_type::pair);
                monitor.set(zmq::sockopt::linger, 0);
                monitor.connect(kMonitor);
                socket.connect(options.endpoint);
            }
            bound = detail::last_endpoint(socket);
        } catch (const zmq::error_t& e) {
            throw IoError(std::string("stream receiver: cannot ") + (pull ? "bind" : "connect to") +
                          " '" + options.endpoint + "': " + e.what());
        }
    }

    ~Impl() {
        if (monitor.handle() != nullptr && socket.handle() != nullptr) {
            zmq_socket_monitor(socket.handle(), nullptr, 0);
        }
    }
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;

    void reject(const std::string& why) {
        ++stats.rejected;
        stats.last_error = why;
        if (!options.log_rejections) {
            return;
        }
        const auto now = Clock::now();
        if (stats.rejected > options.log_burst && logged_once &&
            now - last_log < options.log_interval) {
            ++unlogged;
            return;
        }
        if (unlogged > 0) {
            std::fprintf(stderr, "%s: rejected message (%llu more not shown): %s\n",
                         options.log_name.c_str(), static_cast<unsigned long long>(unlogged),
                         why.c_str());
        } else {
            std::fprintf(stderr, "%s: rejected message: %s\n", options.log_name.c_str(),
                         why.c_str());
        }
        logged_once = true;
        last_log = now;
        unlogged = 0;
    }

    std::optional<schema::DecodedMessage> receive(std::chrono::milliseconds timeout) {
        if (socket.handle() == nullptr) {
            return std::nullopt;
        }
        const bool forever = timeout.count() < 0;
        const auto deadline = forever ? Clock::time_point::max() : Clock::now() + timeout;
        for (;;) {
            std::chrono::milliseconds wait{-1};
            if (!forever) {
                const auto left = deadline - Clock::now();
                wait = std::max(std::chrono::milliseconds(0),
                                std::chrono::ceil<std::chrono::milliseconds>(left));
            }
            bool got = false;
            try {
                got = detail::receive_message(socket, parts, wait);
            } catch (const zmq::error_t& e) {
                if (e.num() == EINTR) {
                    return std::nullopt; // a signal: let the caller look at its flags
                }
                throw IoError("stream receiver '" + bound + "': receive failed: " + e.what());
            }
            if (!got) {
                if (!forever && Clock::now() >= deadline) {
                    return std::nullopt;
                }
                continue;
            }
            views.clear();
            for (auto& p : parts) {
                stats.bytes += p.size();
                views.emplace_back(static_cast<const std::byte*>(p.data()), p.size());
            }
            try {
                schema::DecodedMessage m =
                    decoder.decode(std::span<const schema::WirePartView>(views));
                const std::uint64_t restarts = tracker.restarts();
                const std::uint64_t out_of_order = tracker.out_of_order();
                last_gap = tracker.observe(m.header);
                if (last_gap > 0) {
                    ++stats.gaps;
                    stats.missed += last_gap;
                }
                if (tracker.restarts() != restarts) {
                    ++stats.run_changes;
                } else if (tracker.out_of_order() != out_of_order) {
                    ++stats.out_of_order;
                }
                ++stats.received;
                return m;
            } catch (const SchemaMismatch& e) {
                reject(e.what());
            }
            if (!forever && Clock::now() >= deadline) {
                return std::nullopt;
            }
        }
    }
};

StreamReceiver::StreamReceiver(StreamReceiverOptions options)
    : m_impl(std::make_unique<Impl>(std::move(options))) {}
StreamReceiver::StreamReceiver(StreamReceiver&&) noexcept = default;
StreamReceiver& StreamReceiver::operator=(StreamReceiver&&) noexcept = default;
StreamReceiver::~StreamReceiver() = default;

std::optional<schema::DecodedMessage> StreamReceiver::receive(std::chrono::milliseconds timeout) {
    return m_impl->receive(timeout);
}
std::optional<schema::DecodedMessage> StreamReceiver::receive() {
    return m_impl->receive(m_impl->options.receive_timeout);
}
bool StreamReceiver::wait_connected(std::chrono::milliseconds timeout) {
    Impl& d = *m_impl;
    if (d.options.mode == ReceiveMode::pull_bind || d.connected) {
        return true;
    }
    if (d.monitor.handle() == nullptr) {
        return false; // closed
    }
    std::vector<zmq::message_t> event;
    d.connected = detail::receive_message(d.monitor, event, timeout);
    return d.connected;
}
void StreamReceiver::close() {
    if (m_impl->monitor.handle() != nullptr) {
        zmq_socket_monitor(m_impl->socket.handle(), nullptr, 0);
        m_impl->monitor.close();
    }
    if (m_impl->socket.handle() != nullptr) {
        m_impl->socket.close();
    }
    m_impl->ipc_file.remove();
}
bool StreamReceiver::is_open() const noexcept {
    return m_impl->socket.handle() != nullptr;
}
std::string StreamReceiver::endpoint() const {
    return m_impl->bound;
}
const StreamReceiverOptions& StreamReceiver::options() const noexcept {
    return m_impl->options;
}
const StreamReceiverStats& StreamReceiver::stats() const noexcept {
    return m_impl->stats;
}
const schema::WireSequenceTracker& StreamReceiver::tracker() const noexcept {
    return m_impl->tracker;
}
std::uint64_t StreamReceiver::last_gap() const noexcept {
    return m_impl->last_gap;
}

} // namespace drumbeat::recorder
