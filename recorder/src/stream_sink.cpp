#include "drumbeat/recorder/stream_sink.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_encoder.hpp"
#include "ipc_socket_file.hpp"
#include "zmq_transport.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <span>
#include <thread>

namespace drumbeat::recorder {

namespace {

constexpr int kNoLinger = 0;
constexpr std::size_t kMaxBatchEvents = std::size_t{1} << 24; // the decoder's default limit

void check_options(const StreamSinkOptions& o) {
    if (o.batch_events == 0 || o.batch_events > kMaxBatchEvents) {
        throw ConfigError("", "stream sink option batch_events = " +
                                  std::to_string(o.batch_events) + "; allowed: 1 .. 16777216");
    }
    if (o.high_water_mark <= 0) {
        throw ConfigError("", "stream sink option high_water_mark = " +
                                  std::to_string(o.high_water_mark) + "; allowed: > 0 messages");
    }
    if (o.linger.count() < 0 || o.bye_timeout.count() < 0 || o.join_wait.count() < 0) {
        throw ConfigError("", "stream sink options linger, bye_timeout and join_wait must be "
                              ">= 0 ms");
    }
}

std::uint64_t message_bytes(const schema::WireMessage& m) noexcept {
    std::uint64_t n = 0;
    for (const auto& part : m) {
        n += part.size();
    }
    return n;
}

} // namespace

struct StreamSink::Impl {
    using Clock = std::chrono::steady_clock;

    StreamEndpoint spec;
    StreamSinkOptions options;
    detail::IpcSocketFile ipc_file; // PUB on ipc://PATH: removed after the socket closes
    zmq::context_t context{1};
    zmq::socket_t socket;
    zmq::socket_t monitor; // PUSH only: connection events of `socket` (CONNECTED, DISCONNECTED)
    std::string bound;
    StreamSinkStats stats;

    std::optional<schema::WireEncoder> encoder;
    schema::RunMeta meta; // kept in PUB mode for repeated hellos
    bool ended = false;
    bool stopped = false;       // PUSH: gave up after the stop flag (StreamSinkOptions::stop)
    bool failed = false;        // a send threw IoError: end_run only closes
    bool receiver_left = false; // PUSH: the monitor saw the receiver close its connection
    bool receiver_came = false; // PUSH: the monitor saw a receiver connect
    Clock::time_point last_hello{};

    schema::EventBatch pending;
    bool ids_known = false;
    bool has_ids = false;
    double last_time = 0;

    Impl(const StreamEndpoint& endpoint, const StreamSinkOptions& o) : spec(endpoint), options(o) {
        check_options(options);
        const bool pub = spec.mode == StreamMode::pub_bind;
        if (pub) {
            StreamEndpoint::check_bind(spec.address, options.allow_remote, "stream endpoint");
        }
        try {
            socket = zmq::socket_t(context, pub ? zmq::socket_type::pub : zmq::socket_type::push);
            socket.set(zmq::sockopt::sndhwm, options.high_water_mark);
            socket.set(zmq::sockopt::linger, detail::to_zmq_ms(options.linger));
            socket.set(zmq::sockopt::sndtimeo, 0); // PUSH waits in push_send (poll), PUB never
            if (spec.address.starts_with("tcp://[")) {
                socket.set(zmq::sockopt::ipv6, 1);
            }
            if (pub) {
                ipc_file = detail::IpcSocketFile(spec.address,
                                                 "stream sink: cannot bind '" + spec.address + "'");
                socket.bind(StreamEndpoint::bind_address(spec.address));
                ipc_file.bound();
            } else {
                // Watch for the receiver closing its end: after the bye that is the only sign
                // that everything arrived (see end_run).
                constexpr const char* kMonitor = "inproc://drumbeat-stream-sink-monitor";
                if (zmq_socket_monitor(socket.handle(), kMonitor,
                                       ZMQ_EVENT_CONNECTED | ZMQ_EVENT_DISCONNECTED) != 0) {
                    throw zmq::error_t();
                }
                monitor = zmq::socket_t(context, zmq::socket_type::pair);
                monitor.set(zmq::sockopt::linger, 0);
                monitor.connect(kMonitor);
                socket.connect(spec.address);
            }
            bound = detail::last_endpoint(socket);
        } catch (const zmq::error_t& e) {
            throw IoError(std::string("stream sink: cannot ") + (pub ? "bind" : "connect to") +
                          " '" + spec.address + "': " + e.what());
        }
        pending.events.reserve(options.batch_events);
    }

    /// Closes the monitor, the socket and the context (the last waits up to ZMQ_LINGER while
    /// ZeroMQ delivers what is queued), then removes the socket file of a PUB on ipc://PATH.
    void close() {
        if (monitor.handle() != nullptr) {
            zmq_socket_monitor(socket.handle(), nullptr, 0);
            monitor.close();
        }
        socket.close();
        context.close();
        ipc_file.remove();
    }

    void require_open(const char* what) const {
        if (!encoder) {
            throw InternalError(std::string("StreamSink::") + what + " before begin_run");
        }
        if (ended) {
            throw InternalError(std::string("StreamSink::") + what + " after end_run");
        }
    }

    /// Hands one message to ZeroMQ (see the header for what blocks and what drops).
    /// PUB: repeats the hello when it is due. Called before a message is ENCODED, so that
    /// sequence numbers go out in order.
    void maybe_repeat_hello() {
        if (spec.mode == StreamMode::pub_bind && options.hello_interval.count() > 0 &&
            Clock::now() - last_hello >= options.hello_interval) {
            send_hello();
        }
    }

    void send(schema::WireMessage&& message) {
        const bool pub = spec.mode == StreamMode::pub_bind;
        const std::uint64_t bytes = message_bytes(message);
        if (stopped) {
            ++stats.dropped_after_stop;
            return;
        }
        bool queued = false;
        try {
            queued = pub ? detail::send_message(socket, message, true)
                         : push_send(message, options.send_timeout);
        } catch (const zmq::error_t& e) {
            failed = true;
            throw IoError("stream sink '" + spec.to_string() + "': send failed: " + e.what());
        } catch (const IoError&) {
            failed = true;
            throw;
        }
        if (stopped) {
            ++stats.dropped_after_stop;
            return;
        }
        if (!queued) {
            if (pub) {
                ++stats.not_queued;
                return;
            }
            failed = true;
            throw IoError("stream sink '" + spec.to_string() + "': the receiver took nothing for " +
                          std::to_string(options.send_timeout.count()) +
                          " ms (send_timeout); is drumbeat-record still running?");
        }
        ++stats.messages;
        stats.bytes += bytes;
    }

    [[nodiscard]] bool stop_requested() const noexcept {
        return options.stop != nullptr && options.stop->load();
    }

    /// PUSH: throws IoError once the receiver has closed its connection (a disconnection seen
    /// by the monitor): it stopped recording, so nothing sent from now on would be recorded.
    void require_receiver() {
        while (!receiver_left && read_monitor(std::chrono::milliseconds(0))) {
        }
        if (receiver_left) {
            throw IoError("stream sink '" + spec.to_string() +
                          "': the receiver closed the connection during the run (drumbeat-record "
                          "stops recording on a full disk, a signal or a silence timeout: see "
                          "its log); the stream is incomplete");
        }
    }

    /// PUSH: reads one event of the monitor, waiting up to `wait`; false if none came. A
    /// connection sets receiver_came, a disconnection receiver_left (and no linger: nothing
    /// queued can reach that receiver any more).
    bool read_monitor(std::chrono::milliseconds wait) {
        std::vector<zmq::message_t> parts;
        if (!detail::receive_message(monitor, parts, wait)) {
            return false;
        }
        std::uint16_t event = 0;
        if (!parts.empty() && parts[0].size() >= sizeof(event)) {
            std::memcpy(&event, parts[0].data(), sizeof(event)); // (the event id, then a value)
        }
        if (event == ZMQ_EVENT_CONNECTED) {
            receiver_came = true;
        } else {
            receiver_left = true;
            socket.set(zmq::sockopt::linger, 0);
        }
        return true;
    }

    /// PUSH: queues `message`, waiting at the high-water mark for room, up to `timeout`
    /// (negative: forever). Returns false on timeout. Sets `stopped` (and returns false) when it
    /// would wait, or a signal interrupts the wait, while the stop flag is set. Throws IoError
    /// at once when the receiver has closed its end, also while waiting.
    bool push_send(schema::WireMessage& message, std::chrono::milliseconds timeout) {
        const auto start = Clock::now();
        for (;;) {
            require_receiver();
            if (detail::send_message(socket, message, true)) {
                return true;
            }
            if (stop_requested()) {
                stop_sending();
                return false;
            }
            std::chrono::milliseconds wait{-1};
            if (timeout.count() >= 0) {
                const auto left = timeout - std::chrono::duration_cast<std::chrono::milliseconds>(
                                                Clock::now() - start);
                if (left.count() <= 0) {
                    return false;
                }
                wait = left;
            }
            std::array<zmq::pollitem_t, 2> items = {
                {{socket.handle(), 0, ZMQ_POLLOUT, 0}, {monitor.handle(), 0, ZMQ_POLLIN, 0}}};
            try {
                zmq::poll(items.data(), items.size(), wait);
            } catch (const zmq::error_t& e) {
                if (e.num() != EINTR) {
                    throw;
                }
                // A signal: the loop looks at the stop flag before waiting again.
            }
        }
    }

    /// Gives up sending for good (the caller is stopping): later messages are dropped and
    /// closing does not wait for queued ones.
    void stop_sending() {
        stopped = true;
        socket.set(zmq::sockopt::linger, 0);
    }

    /// Waits up to `wait` for the receiver to close its end; true if it did. A signal ends the
    /// wait early (false).
    bool receiver_closes(std::chrono::milliseconds wait) {
        const auto end = Clock::now() + wait;
        try {
            while (!receiver_left) {
                const auto left =
                    std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
                if (left.count() <= 0 || !read_monitor(left)) {
                    return false;
                }
            }
            return true;
        } catch (const zmq::error_t& e) {
            if (e.num() == EINTR) {
                return false;
            }
            throw;
        }
    }

    void send_hello() {
        last_hello = Clock::now();
        ++stats.hellos;
        send(encoder->hello(meta));
    }

    void send_pending() {
        if (pending.empty()) {
            return;
        }
        maybe_repeat_hello();
        schema::WireMessage m = encoder->events(pending);
        stats.events += pending.size();
        pending.clear();
        send(std::move(m));
    }

    void add_events(const schema::EventBatch& batch) {
        batch.validate();
        if (batch.empty()) {
            return;
        }
        if (ids_known && has_ids != batch.has_ids()) {
            throw SchemaMismatch("stream sink: a batch " +
                                 std::string(batch.has_ids() ? "with" : "without") +
                                 " particle ids after batches " + (has_ids ? "with" : "without") +
                                 " them; allowed: the same for the whole run");
        }
        if (ids_known && batch.events.front().time < last_time) {
            throw SchemaMismatch(
                "stream sink: batch starts at t = " + std::to_string(batch.events.front().time) +
                " s, before the previous batch ended (t = " + std::to_string(last_time) +
                " s); allowed: time order");
        }
        ids_known = true;
        has_ids = batch.has_ids();
        last_time = batch.events.back().time;
        std::size_t at = 0;
        while (at < batch.size()) {
            const std::size_t room = options.batch_events - pending.size();
            const std::size_t take = std::min(room, batch.size() - at);
            const auto first = batch.events.begin() + static_cast<std::ptrdiff_t>(at);
            pending.events.insert(pending.events.end(), first,
                                  first + static_cast<std::ptrdiff_t>(take));
            if (has_ids) {
                const auto id0 = batch.ids.begin() + static_cast<std::ptrdiff_t>(at);
                pending.ids.insert(pending.ids.end(), id0, id0 + static_cast<std::ptrdiff_t>(take));
            }
            at += take;
            if (pending.size() == options.batch_events) {
                send_pending();
            }
        }
    }
};

StreamSink::StreamSink(std::string_view spec, const StreamSinkOptions& options)
    : StreamSink(StreamEndpoint::parse(spec), options) {}

StreamSink::StreamSink(const StreamEndpoint& endpoint, const StreamSinkOptions& options)
    : m_impl(std::make_unique<Impl>(endpoint, options)) {}

StreamSink::StreamSink(StreamSink&&) noexcept = default;
StreamSink& StreamSink::operator=(StreamSink&&) noexcept = default;
StreamSink::~StreamSink() = default;

void StreamSink::begin_run(const schema::RunMeta& meta) {
    Impl& s = *m_impl;
    if (s.encoder) {
        throw InternalError("StreamSink::begin_run called twice");
    }
    if (s.ended) {
        throw InternalError("StreamSink::begin_run after close");
    }
    if (meta.schema_version != schema::kSchemaVersion) {
        throw SchemaMismatch(
            "stream sink: run meta schema_version " + std::to_string(meta.schema_version) +
            "; this drumbeat speaks version " + std::to_string(schema::kSchemaVersion));
    }
    s.encoder.emplace(schema::RunId::from_hex(meta.run_id));
    s.meta = meta;
    if (s.spec.mode == StreamMode::pub_bind && s.options.join_wait.count() > 0) {
        std::this_thread::sleep_for(s.options.join_wait);
    }
    s.send_hello();
    if (s.spec.mode == StreamMode::push_connect) {
        s.meta = {}; // never repeated on PUSH: free the particle table
    }
}

void StreamSink::write_events(const schema::EventBatch& batch) {
    m_impl->require_open("write_events");
    m_impl->add_events(batch);
}

void StreamSink::write_frame(const schema::Frame& frame) {
    Impl& s = *m_impl;
    s.require_open("write_frame");
    s.send_pending();
    s.maybe_repeat_hello();
    schema::WireMessage m = s.encoder->frame(frame);
    ++s.stats.frames;
    s.send(std::move(m));
}

void StreamSink::write_ledger(const schema::LedgerRecord& row) {
    Impl& s = *m_impl;
    s.require_open("write_ledger");
    s.send_pending();
    s.maybe_repeat_hello();
    schema::WireMessage m = s.encoder->ledger(std::span(&row, 1));
    ++s.stats.ledger_rows;
    s.send(std::move(m));
}

void StreamSink::flush() {
    m_impl->require_open("flush");
    m_impl->send_pending();
}

void StreamSink::end_run(const RunStatus& status) {
    Impl& s = *m_impl;
    s.require_open("end_run");
    if (s.failed) {
        // A send already threw (the receiver left or took nothing): no bye, no lingering.
        s.ended = true;
        s.socket.set(zmq::sockopt::linger, 0);
        s.close();
        return;
    }
    s.send_pending();
    schema::StreamTotals totals;
    totals.complete = status.complete;
    totals.reason = status.reason.empty() && status.complete ? "complete" : status.reason;
    totals.end_time = status.end_time;
    totals.events = s.stats.events;
    totals.frames = s.stats.frames;
    totals.ledger_rows = s.stats.ledger_rows;
    schema::WireMessage bye = s.encoder->bye(totals);
    s.ended = true;
    const std::uint64_t bytes = message_bytes(bye);
    const bool push = s.spec.mode == StreamMode::push_connect;
    bool queued = false;
    try {
        if (s.stopped) {
            // Stopping: the bye goes out only if ZeroMQ takes it at once.
            queued = detail::send_message(s.socket, bye, true);
        } else if (push) {
            queued = s.push_send(bye, s.options.bye_timeout);
        } else {
            s.socket.set(zmq::sockopt::sndtimeo, detail::to_zmq_ms(s.options.bye_timeout));
            queued = detail::send_message(s.socket, bye, false);
        }
        // ZeroMQ has no delivery receipt, and a PULL that is behind (its queue at the high-water
        // mark) loses what it had buffered if the sender closes first (seen with libzmq 4.3 on
        // ipc and tcp). So the sender waits for the receiver to close its end, which a
        // recorder does once it has read the bye (and with it everything before it).
        if (push && queued && !s.stopped) {
            s.stats.receiver_closed = s.receiver_closes(s.options.linger);
        }
    } catch (const zmq::error_t& e) {
        s.close();
        throw IoError("stream sink '" + s.spec.to_string() + "': sending bye failed: " + e.what());
    } catch (const IoError&) {
        s.close(); // the receiver left before the bye
        throw;
    }
    s.close(); // waits while ZeroMQ delivers what is queued, for up to `linger`
    if (s.stopped) {
        if (!queued) {
            ++s.stats.dropped_after_stop;
        } else {
            ++s.stats.messages;
            s.stats.bytes += bytes;
        }
        return;
    }
    if (push && !s.receiver_came) {
        throw IoError("stream sink '" + s.spec.to_string() +
                      "': no receiver connected during the run, so nothing of it was delivered "
                      "(start the receiver first: drumbeat-record --listen ADDRESS, or "
                      "drumbeat-analyze live --listen ADDRESS)");
    }
    if (!queued) {
        throw IoError("stream sink '" + s.spec.to_string() +
                      "': the receiver did not take the bye "
                      "within " +
                      std::to_string(s.options.bye_timeout.count()) +
                      " ms (bye_timeout); it may have stopped before the end of the run");
    }
    ++s.stats.messages;
    s.stats.bytes += bytes;
}

void StreamSink::close() noexcept {
    Impl& s = *m_impl;
    s.ended = true;
    if (s.socket.handle() != nullptr) {
        (void)zmq_setsockopt(s.socket.handle(), ZMQ_LINGER, &kNoLinger, sizeof(kNoLinger));
    }
    s.close();
}

const StreamEndpoint& StreamSink::endpoint_spec() const noexcept {
    return m_impl->spec;
}
std::string StreamSink::endpoint() const {
    return m_impl->bound;
}
const StreamSinkStats& StreamSink::stats() const noexcept {
    return m_impl->stats;
}

} // namespace drumbeat::recorder
