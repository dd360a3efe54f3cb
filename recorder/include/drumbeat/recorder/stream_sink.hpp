#pragma once
/// @file stream_sink.hpp
/// An EventSink that streams a run over ZeroMQ with the wire codec (docs/STREAM_PROTOCOL.md;
/// conventions and slow-joiner behaviour in docs/RECORDER_STREAMS.md "Streams").
///
///   recorder::StreamSink sink("tcp://127.0.0.1:5555");      // lossless PUSH, connects
///   recorder::StreamSink live("pub:tcp://127.0.0.1:5556");  // best-effort PUB, binds
///
/// Messages, in order: `hello` (the full RunMeta) at begin_run; `events` re-batched to
/// `batch_events` per message whatever batch sizes the engine hands in (a partial batch goes out
/// before every frame, at flush() and at end_run); `frame`; `ledger` (one row per message); `bye`
/// with the totals this sink sent and the RunStatus's complete flag, reason and end time.
///
/// PUSH mode (lossless): every send blocks while the high-water mark is reached (backpressure to
/// the simulation); nothing is dropped. If `send_timeout` is finite and a send waits longer, the
/// sink throws IoError (the receiver is stuck). A receiver that closes its connection during the
/// run (drumbeat-record stopping on a full disk, a signal or a silence timeout; a receiver that
/// dies) makes the sink throw IoError at once. PUB mode (best effort): sends never
/// block; a message that finds the queue of a subscriber full is dropped for that subscriber
/// (ZeroMQ counts nothing: the receiver sees the gap in the sequence numbers). In PUB mode the
/// hello is repeated every `hello_interval` of wall time (same run id, next sequence number) so a
/// subscriber that joined late learns the meta, and begin_run waits `join_wait` after binding so
/// that subscribers already trying to connect are attached before the hello goes out.
///
/// Not thread-safe: the engine calls it from one thread. Sending runs on the calling thread;
/// ZeroMQ's I/O thread does the socket work.
#include "drumbeat/recorder/event_sink.hpp"
#include "drumbeat/recorder/stream_endpoint.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

namespace drumbeat::recorder {

struct StreamSinkOptions {
    /// Events per `events` message (1 .. 16 Mi; ~38 B per event on the wire: 4,096 ≈ 156 KiB).
    std::size_t batch_events = 4096;
    /// ZMQ_SNDHWM in messages (> 0). With a PULL receiver the total in flight is about twice this
    /// (its receive queue has the same default).
    int high_water_mark = 64;
    /// ZMQ_LINGER: how long closing the sink may wait for queued messages to reach the receiver.
    /// PUSH: also the longest wait, after the bye, for the receiver to close its end (the only
    /// sign ZeroMQ gives that everything arrived; see end_run).
    std::chrono::milliseconds linger{10'000};
    /// PUSH: longest wait of one data send at the high-water mark; negative = wait forever
    /// (lossless backpressure, the default). Exceeding it throws IoError. A receiver that closes
    /// its end during the run (drumbeat-record does when it stops recording) makes the next send,
    /// or the one waiting, throw IoError at once, whatever this timeout.
    std::chrono::milliseconds send_timeout{-1};
    /// PUSH: a stop flag (set by the program's SIGINT/SIGTERM handler), or null. A send that
    /// would have to wait while it is set, or is interrupted by a signal (EINTR) once it is set,
    /// gives up instead: that message and every later one are dropped and counted
    /// (stats().dropped_after_stop), end_run sends the bye only if ZeroMQ takes it at once and
    /// throws nothing for it, and closing does not linger. The caller is stopping and marks its
    /// run incomplete; the receiver sees a stream that ends early. Without a flag a send
    /// interrupted by a signal goes on waiting.
    const std::atomic<bool>* stop = nullptr;
    /// PUB: bind an address reachable from other machines (StreamEndpoint::check_bind); without
    /// it only loopback and ipc.
    bool allow_remote = false;
    /// Longest wait to queue the final `bye` (both modes); exceeding it makes end_run throw
    /// IoError after closing the socket.
    std::chrono::milliseconds bye_timeout{10'000};
    /// PUB only: wait after binding, before the hello, for subscribers to attach (0: none).
    std::chrono::milliseconds join_wait{200};
    /// PUB only: repeat the hello at most this often (wall time; 0 or negative: never).
    std::chrono::milliseconds hello_interval{1'000};
};

/// What the sink sent (and, in PUB mode, could not hand to ZeroMQ at all).
struct StreamSinkStats {
    std::uint64_t messages = 0;    ///< messages handed to ZeroMQ, hellos included
    std::uint64_t hellos = 0;      ///< hello messages (> 1: repeated in PUB mode)
    std::uint64_t events = 0;      ///< events sent
    std::uint64_t frames = 0;      ///< frames sent
    std::uint64_t ledger_rows = 0; ///< ledger rows sent
    std::uint64_t bytes = 0;       ///< payload bytes of all parts sent
    std::uint64_t not_queued = 0;  ///< PUB: messages ZeroMQ refused (never in PUSH mode)
    /// PUSH: messages given up after the stop flag was set (see StreamSinkOptions::stop).
    std::uint64_t dropped_after_stop = 0;
    /// PUSH: the receiver closed its end after the bye (within `linger`): everything arrived.
    /// false: it did not within `linger` (it may still be reading, or it keeps its socket open).
    bool receiver_closed = false;
};

class StreamSink final : public EventSink {
public:
    /// Parses `spec` (StreamEndpoint::parse: throws ConfigError) and validates `options` (throws
    /// ConfigError naming the option). Creates the socket and binds (PUB) or connects (PUSH) at
    /// once: IoError if the address cannot be bound (in use, bad interface, unwritable ipc path).
    explicit StreamSink(std::string_view spec, const StreamSinkOptions& options = {});
    StreamSink(const StreamEndpoint& endpoint, const StreamSinkOptions& options);
    StreamSink(StreamSink&&) noexcept;
    StreamSink& operator=(StreamSink&&) noexcept;
    StreamSink(const StreamSink&) = delete;
    StreamSink& operator=(const StreamSink&) = delete;
    /// Closes the socket (waiting up to `linger`); a run not ended sends no bye (the receiver
    /// sees an incomplete stream).
    ~StreamSink() override;

    /// Sends hello. Throws SchemaMismatch if meta.schema_version != kSchemaVersion or meta.run_id
    /// is not 32 hex digits; throws InternalError if called twice.
    void begin_run(const schema::RunMeta& meta) override;
    /// Throws SchemaMismatch for a batch the codec refuses (EventBatch::validate, kinds, times
    /// before the previous batch's last) or whose ids presence differs from earlier batches.
    void write_events(const schema::EventBatch& batch) override;
    void write_frame(const schema::Frame& frame) override;
    void write_ledger(const schema::LedgerRecord& row) override;
    /// Sends the partial event batch (a stream has no durability beyond that).
    void flush() override;
    /// Sends the partial batch and the bye, then closes the socket. PUSH: before closing, waits
    /// up to `linger` for the receiver to close its end (drumbeat-record does once it has read
    /// the bye): a PULL that is behind loses what it had buffered if the sender disconnects
    /// first (libzmq 4.3), so closing early could cost the tail of the run. stats()
    /// .receiver_closed says whether that confirmation came. PUSH: if no receiver connected
    /// during the run (nor while it waited), nothing was delivered: IoError after closing.
    void end_run(const RunStatus& status) override;
    /// Ends the stream at once, without a bye and without lingering: closes the socket and
    /// removes the socket file of a PUB on ipc://PATH (what the destructor does, for a caller
    /// about to leave by std::_Exit). Every later call but this one and the destructor throws
    /// InternalError.
    void close() noexcept;

    [[nodiscard]] const StreamEndpoint& endpoint_spec() const noexcept;
    /// The address bound or connected; for a PUB on tcp://HOST:* the port chosen.
    [[nodiscard]] std::string endpoint() const;
    [[nodiscard]] const StreamSinkStats& stats() const noexcept;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace drumbeat::recorder
