#pragma once
/// @file stream_receiver.hpp
/// The receiving end of a stream (docs/STREAM_PROTOCOL.md; conventions in docs/RECORDER_STREAMS.md
/// "Streams"): a PULL socket that binds (lossless; drumbeat-record) or a SUB socket that connects
/// to a `pub:` sender (best effort; live viewers). Used by drumbeat-record and the analyzer's
/// live mode.
///
///   recorder::StreamReceiver rx({.endpoint = "tcp://127.0.0.1:*"});
///   std::cerr << rx.endpoint();                  // tcp://127.0.0.1:45123
///   while (auto m = rx.receive(std::chrono::seconds(1))) { ... m->header, m->body ... }
///
/// receive() returns only messages the decoder accepts. A malformed message or one of another
/// schema version is counted (stats().rejected, last_error), logged on stderr (at most one line
/// per `log_interval` after the first `log_burst`, with the count of those not logged), and
/// skipped: it is never returned and never fatal. Every accepted message goes through a
/// WireSequenceTracker: stats() counts gaps (jumps in the sequence numbers), the messages missed in
/// them, duplicates or late messages, and run id changes. The receiver does not interpret the
/// stream (hello/bye bracket, totals): that is the caller's (e.g. StreamRecorder).
///
/// Not thread-safe: one thread receives.
#include "drumbeat/schema/wire_decoder.hpp"
#include "drumbeat/schema/wire_message.hpp"
#include "drumbeat/schema/wire_sequence_tracker.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::recorder {

enum class ReceiveMode {
    pull_bind,   ///< PULL that binds `endpoint` (a PUSH sender connects): lossless
    sub_connect, ///< SUB that connects to `endpoint` (a `pub:` sender binds it): best effort
};

struct StreamReceiverOptions {
    /// tcp://HOST:PORT, tcp://HOST:* (pull_bind: the system picks the port; see endpoint()) or
    /// ipc:///PATH.
    std::string endpoint;
    ReceiveMode mode = ReceiveMode::pull_bind;
    /// pull_bind: bind an address reachable from other machines (StreamEndpoint::check_bind);
    /// without it only loopback and ipc.
    bool allow_remote = false;
    /// Timeout of receive() without argument; negative: wait forever.
    std::chrono::milliseconds receive_timeout{1'000};
    /// ZMQ_RCVHWM in messages (> 0).
    int high_water_mark = 64;
    /// sub_connect: the message types to subscribe to, by name ("hello", "frame", ...); empty:
    /// every type. A live view that decodes frames needs "hello" too.
    std::vector<std::string> subscriptions{};
    /// Per-message limits of the decoder. ZMQ_MAXMSGSIZE (the largest single part ZeroMQ accepts
    /// before dropping the connection) is set from them.
    schema::WireLimits limits{};
    /// Log the first `log_burst` rejected messages on stderr, then at most one per
    /// `log_interval` (with the count of those not shown); every one is counted.
    std::size_t log_burst = 10;
    std::chrono::milliseconds log_interval{1'000};
    bool log_rejections = true;
    /// A prefix for log lines ("drumbeat-record").
    std::string log_name = "drumbeat stream receiver";
};

struct StreamReceiverStats {
    std::uint64_t received = 0;     ///< messages accepted (returned by receive)
    std::uint64_t rejected = 0;     ///< malformed or unknown-version messages skipped
    std::string last_error;         ///< the decoder's message for the last rejected one
    std::uint64_t gaps = 0;         ///< jumps in the sequence numbers (each a run of lost messages)
    std::uint64_t missed = 0;       ///< messages lost in those gaps
    std::uint64_t out_of_order = 0; ///< duplicates or late messages (sequence below the expected)
    std::uint64_t run_changes = 0;  ///< messages whose run id differs from the one before
    std::uint64_t bytes = 0;        ///< bytes of all parts received, rejected ones included
};

class StreamReceiver {
public:
    /// Creates the socket and binds or connects. Throws ConfigError for a bad endpoint or option,
    /// IoError when the address cannot be bound (in use, unwritable ipc path...).
    explicit StreamReceiver(StreamReceiverOptions options);
    StreamReceiver(StreamReceiver&&) noexcept;
    StreamReceiver& operator=(StreamReceiver&&) noexcept;
    StreamReceiver(const StreamReceiver&) = delete;
    StreamReceiver& operator=(const StreamReceiver&) = delete;
    ~StreamReceiver();

    /// The next accepted message if one arrives within `timeout` (negative: wait forever);
    /// rejected messages in between are skipped (the timeout covers them too).
    [[nodiscard]] std::optional<schema::DecodedMessage> receive(std::chrono::milliseconds timeout);
    [[nodiscard]] std::optional<schema::DecodedMessage> receive();

    /// sub_connect: waits up to `timeout` until the SUB has connected to the sender (ZeroMQ's
    /// connection event); true once it has, false on timeout or after close(). A `pub:` sender
    /// drops what it sends before then. pull_bind: true at once (the socket is bound).
    [[nodiscard]] bool wait_connected(std::chrono::milliseconds timeout);

    /// Closes the socket now (receive() then returns nothing at once). A lossless sender waits
    /// for this after its bye (StreamSink::end_run): close as soon as the bye has been read.
    void close();
    [[nodiscard]] bool is_open() const noexcept;

    /// The address bound (ZMQ_LAST_ENDPOINT: tcp://127.0.0.1:* becomes the chosen port) or
    /// connected to.
    [[nodiscard]] std::string endpoint() const;
    [[nodiscard]] const StreamReceiverOptions& options() const noexcept;
    [[nodiscard]] const StreamReceiverStats& stats() const noexcept;
    /// The tracker of the current run (its lost() and first_sequence() are per run).
    [[nodiscard]] const schema::WireSequenceTracker& tracker() const noexcept;
    /// Messages lost just before the last accepted one (0 if none).
    [[nodiscard]] std::uint64_t last_gap() const noexcept;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace drumbeat::recorder
