#pragma once
/// @file stream_recorder.hpp
/// The logic of `drumbeat-record` (docs/RECORDER_STREAMS.md "Streams"): receives ONE run from a
/// StreamReceiver and writes it through an EventSink (a FileSink, so the file equals the one the
/// file sink writes directly; a FanOutSink to forward as well), then checks the bye totals.
///
///   hello        opens the run: sink.begin_run(meta). A repeated hello of the same run id is a
///                no-op; a hello of another run id is ignored and counted (`other_runs`), and so
///                is every message of that run (`other_run_messages`): one run per recording.
///   events, frame, ledger   written in arrival order, after checks the file would make anyway
///                (pair index in the pair table, particle count, time order, ids throughout or
///                never); a message failing them is counted in `refused`, logged and not written.
///                Messages before the hello are counted (`before_hello`) and dropped.
///   sequence     a jump counts a gap and its messages as `missed`; a message of a gap that
///                comes later (`late`) is no longer missed and is written if it still passes the
///                checks above; a sequence number handled already (`duplicates`) is dropped, so
///                a repeated message is never written twice.
///   bye          ends the run and closes the receiver at once (a lossless StreamSink waits for
///                that before disconnecting, see StreamSink::end_run); complete only if the bye
///                says complete, its totals equal what was written, and no sequence gap or refusal
///                occurred. Otherwise the file is closed marked incomplete and `message` says what
///                differed.
///   silence      no message for `silence_timeout` after the hello (the sender died): the file
///                is closed marked incomplete. The `stop` flag (SIGINT/SIGTERM) does the same.
///   sink error   the sink failed (a full disk): the receiver is closed at once (a lossless
///                StreamSink then fails its next send instead of filling its queue), the sink is
///                ended incomplete as far as it can be.
/// However a recording that got its hello ends, the receiver is closed before the sink is ended,
/// so a sender still running learns at once that nothing more is recorded (without a hello the
/// receiver stays open).
///
/// Malformed and unknown-version messages never reach this class: the receiver rejects, logs
/// and counts them (reported here as `rejected`).
#include "drumbeat/recorder/event_sink.hpp"
#include "drumbeat/recorder/stream_receiver.hpp"
#include "drumbeat/schema/wire_stream_totals.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace drumbeat::recorder {

struct StreamRecorderOptions {
    /// Longest wait for the hello; negative: forever (until `stop`).
    std::chrono::milliseconds hello_timeout{-1};
    /// Longest silence after the hello before the run is closed as incomplete (> 0).
    std::chrono::milliseconds silence_timeout{10'000};
    /// How often the stop flag and the timeouts are looked at while no message arrives.
    std::chrono::milliseconds poll_interval{100};
    /// Prefix of log lines on stderr; empty: no log lines.
    std::string log_name = "drumbeat-record";
};

enum class RecordEnd {
    complete,   ///< bye received, complete, totals match
    incomplete, ///< bye received but the sender's run was not complete, or totals differ
    silence,    ///< the sender went silent after the hello (died)
    stopped,    ///< the stop flag was raised
    no_hello,   ///< nothing was recorded (no hello before stop or hello_timeout)
    sink_error, ///< the sink failed (disk full...); the file is closed incomplete
};

struct RecordResult {
    RecordEnd end = RecordEnd::no_hello;
    std::string message;      ///< one line saying how the recording ended
    std::string run_id;       ///< the recorded run ("" if none)
    std::uint64_t events = 0; ///< written to the sink
    std::uint64_t frames = 0;
    std::uint64_t ledger_rows = 0;
    double last_time = 0;                    ///< s, latest time written (events, frames, ledger)
    std::optional<schema::StreamTotals> bye; ///< the sender's totals, when a bye came
    std::uint64_t rejected = 0;              ///< malformed / unknown-version (the receiver's count)
    std::string last_rejection;              ///< the receiver's last error text
    std::uint64_t refused = 0;    ///< well-formed messages whose contents could not be written
    std::uint64_t gaps = 0;       ///< jumps in this run's sequence numbers
    std::uint64_t missed = 0;     ///< messages lost in them (less those that came late)
    std::uint64_t late = 0;       ///< messages of a gap that came after later ones
    std::uint64_t duplicates = 0; ///< messages whose sequence number was handled already
    std::uint64_t other_runs = 0; ///< hellos of another run id (ignored)
    std::uint64_t other_run_messages = 0; ///< messages of another run id (ignored, hellos included)
    std::uint64_t before_hello = 0;       ///< messages that came before any hello (dropped)

    [[nodiscard]] bool complete() const noexcept { return end == RecordEnd::complete; }
};

class StreamRecorder {
public:
    /// Throws ConfigError for silence_timeout <= 0 or poll_interval <= 0.
    StreamRecorder(StreamReceiver& receiver, EventSink& sink, StreamRecorderOptions options = {});

    /// Records one run. `stop` is polled (e.g. set by a SIGINT/SIGTERM handler). Returns how it
    /// ended; sink errors are caught, reported as sink_error, and the sink is ended incomplete.
    RecordResult run(const std::atomic<bool>& stop);

private:
    StreamReceiver& m_receiver;
    EventSink& m_sink;
    StreamRecorderOptions m_options;
};

/// One summary line: "run <id>: complete; 1000 events, 3 frames, 3 ledger rows; rejected 0; ..."
[[nodiscard]] std::string summary_line(const RecordResult& result);

} // namespace drumbeat::recorder
