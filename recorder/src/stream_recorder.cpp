#include "drumbeat/recorder/stream_recorder.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace drumbeat::recorder {

namespace {

using Clock = std::chrono::steady_clock;

std::string totals_text(std::uint64_t events, std::uint64_t frames, std::uint64_t rows) {
    return std::to_string(events) + " events, " + std::to_string(frames) + " frames, " +
           std::to_string(rows) + " ledger rows";
}

std::string seconds_text(std::chrono::milliseconds ms) {
    std::ostringstream out;
    out << static_cast<double>(ms.count()) / 1000.0 << " s";
    return out.str();
}

/// The state of the one run being recorded.
class Session {
public:
    Session(EventSink& sink, const StreamRecorderOptions& options, RecordResult& result)
        : m_sink(sink), m_options(options), m_result(result) {}

    [[nodiscard]] bool open() const noexcept { return m_open; }
    /// A message of the run being recorded (true for its hello and bye too).
    [[nodiscard]] bool ours(const schema::WireHeader& h) const noexcept {
        return m_started && h.run_id == m_run;
    }

    /// Handles one accepted message; returns true when the run is over (bye).
    bool handle(const schema::DecodedMessage& m) {
        if (!m_open) {
            if (const auto* hello = std::get_if<schema::HelloMessage>(&m.body)) {
                start(m.header, hello->meta);
            } else {
                ++m_result.before_hello;
            }
            return false;
        }
        if (m.header.run_id != m_run) {
            ++m_result.other_run_messages;
            if (m.type() == schema::WireType::hello && m_other_hellos.insert(m.header.run_id)) {
                ++m_result.other_runs;
                log("ignoring the hello of another run " + m.header.run_id.to_hex() +
                    " while recording " + m_result.run_id + " (one run per recording)");
            }
            return false;
        }
        const std::uint64_t seq = m.header.sequence;
        if (seq < m_expected) {
            if (!m_missing.fill(seq)) {
                // Already handled: written once, not twice.
                ++m_result.duplicates;
                log("a second message with sequence " + std::to_string(seq) +
                    " (a duplicate): not written again");
                return false;
            }
            // Late, after later ones: counted missed when its gap opened; written now if its
            // contents still fit (the time-order checks refuse it otherwise).
            --m_result.missed;
            ++m_result.late;
            log("sequence " + std::to_string(seq) + " arrived late (after " +
                std::to_string(m_expected - 1) + ")");
        } else {
            if (seq > m_expected) {
                ++m_result.gaps;
                m_result.missed += seq - m_expected;
                m_missing.open(m_expected, seq);
                log("sequence gap: " + std::to_string(seq - m_expected) +
                    " messages missing before sequence " + std::to_string(seq));
            }
            m_expected = seq + 1;
        }
        return std::visit([this](const auto& body) { return write(body); }, m.body);
    }

    void finish(bool complete, const std::string& reason) {
        RunStatus status;
        status.complete = complete;
        status.reason = reason;
        status.end_time = m_result.last_time;
        if (m_result.bye && complete) {
            status.end_time = m_result.bye->end_time;
        }
        status.events = m_result.events;
        status.frames = m_result.frames;
        status.ledger_rows = m_result.ledger_rows;
        m_open = false;
        m_sink.end_run(status);
    }

private:
    /// The sequence numbers still missing, as half-open ranges [lo, hi) in arrival order. At
    /// most kMaxRanges are kept (the oldest go first): a message of a forgotten range counts as
    /// a duplicate, and the run stays incomplete through its count in `missed`.
    struct MissingRanges {
        static constexpr std::size_t kMaxRanges = 4096;
        std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;
        void open(std::uint64_t lo, std::uint64_t hi) {
            if (ranges.size() == kMaxRanges) {
                ranges.erase(ranges.begin());
            }
            ranges.emplace_back(lo, hi);
        }
        /// Takes `seq` out of its range; false if no range holds it (already handled).
        bool fill(std::uint64_t seq) {
            for (auto it = ranges.begin(); it != ranges.end(); ++it) {
                const auto [lo, hi] = *it;
                if (seq < lo || seq >= hi) {
                    continue;
                }
                ranges.erase(it);
                if (seq + 1 < hi) {
                    ranges.emplace_back(seq + 1, hi);
                }
                if (lo < seq) {
                    ranges.emplace_back(lo, seq);
                }
                return true;
            }
            return false;
        }
    };

    /// A tiny set of run ids (the number of strangers is small, and only the first counts).
    struct RunIdSet {
        std::vector<schema::RunId> ids;
        bool insert(const schema::RunId& id) {
            if (std::find(ids.begin(), ids.end(), id) != ids.end()) {
                return false;
            }
            ids.push_back(id);
            return true;
        }
    };

    void start(const schema::WireHeader& header, const schema::RunMeta& meta) {
        m_run = header.run_id;
        m_result.run_id = meta.run_id;
        m_particles = meta.particles.size();
        m_pairs = meta.pairs.size();
        m_expected = header.sequence + 1;
        if (header.sequence > 0) {
            ++m_result.gaps;
            m_result.missed += header.sequence;
        }
        m_open = true;
        m_started = true;
        m_sink.begin_run(meta);
    }

    void refuse(const std::string& why) {
        ++m_result.refused;
        log("not written: " + why);
    }

    void log(const std::string& line) {
        if (m_options.log_name.empty()) {
            return;
        }
        // At most 20 lines per run: the summary has the counts.
        if (++m_lines <= 20) {
            std::fprintf(stderr, "%s: %s\n", m_options.log_name.c_str(), line.c_str());
        } else if (m_lines == 21) {
            std::fprintf(stderr, "%s: (further messages of this kind not shown)\n",
                         m_options.log_name.c_str());
        }
    }

    void seen(double t) { m_result.last_time = std::max(m_result.last_time, t); }

    bool write(const schema::HelloMessage&) { return false; } // same run id again: a no-op

    bool write(const schema::EventsMessage& msg) {
        const schema::EventBatch& batch = msg.batch;
        if (batch.empty()) {
            return false;
        }
        for (const auto& e : batch.events) {
            if (e.pair >= m_pairs) {
                refuse("an events message with pair index " + std::to_string(e.pair) +
                       "; the run's pair table has " + std::to_string(m_pairs) + " entries");
                return false;
            }
        }
        if (m_any_events && batch.events.front().time < m_last_event) {
            refuse("an events message starting at t = " +
                   std::to_string(batch.events.front().time) + " s, before the last event written");
            return false;
        }
        if (m_any_events && batch.has_ids() != m_ids) {
            refuse("an events message with ids present differently from earlier messages");
            return false;
        }
        m_sink.write_events(batch);
        m_any_events = true;
        m_ids = batch.has_ids();
        m_last_event = batch.events.back().time;
        m_result.events += batch.size();
        seen(m_last_event);
        return false;
    }

    bool write(const schema::FrameMessage& msg) {
        const schema::Frame& f = msg.frame;
        if (f.particle_count() != m_particles) {
            refuse("a frame of " + std::to_string(f.particle_count()) + " particles; the run has " +
                   std::to_string(m_particles));
            return false;
        }
        if (m_result.frames > 0 && f.time < m_last_frame) {
            refuse("a frame at t = " + std::to_string(f.time) + " s, before the previous frame");
            return false;
        }
        m_sink.write_frame(f);
        ++m_result.frames;
        m_last_frame = f.time;
        seen(f.time);
        return false;
    }

    bool write(const schema::LedgerMessage& msg) {
        if (m_result.ledger_rows > 0 && msg.rows.front().time < m_last_row) {
            refuse("ledger rows at t = " + std::to_string(msg.rows.front().time) +
                   " s, before the previous row");
            return false;
        }
        for (const auto& row : msg.rows) {
            m_sink.write_ledger(row);
            ++m_result.ledger_rows;
        }
        m_last_row = msg.rows.back().time;
        seen(m_last_row);
        return false;
    }

    bool write(const schema::ByeMessage& msg) {
        m_result.bye = msg.totals;
        return true;
    }

    EventSink& m_sink;
    const StreamRecorderOptions& m_options;
    RecordResult& m_result;
    bool m_open = false;
    bool m_started = false;
    schema::RunId m_run;
    std::size_t m_particles = 0;
    std::size_t m_pairs = 0;
    std::uint64_t m_expected = 0;
    MissingRanges m_missing;
    bool m_any_events = false;
    bool m_ids = false;
    double m_last_event = 0;
    double m_last_frame = 0;
    double m_last_row = 0;
    RunIdSet m_other_hellos;
    int m_lines = 0;
};

/// Decides how a run that got its bye ended.
void judge_bye(RecordResult& r) {
    const schema::StreamTotals& t = *r.bye;
    std::vector<std::string> problems;
    if (t.events != r.events || t.frames != r.frames || t.ledger_rows != r.ledger_rows) {
        problems.push_back("the sender's bye reports " +
                           totals_text(t.events, t.frames, t.ledger_rows) + ", " +
                           totals_text(r.events, r.frames, r.ledger_rows) + " were written");
    }
    if (r.missed > 0) {
        problems.push_back(std::to_string(r.missed) + " messages missing in " +
                           std::to_string(r.gaps) + " sequence gaps");
    }
    if (r.refused > 0) {
        problems.push_back(std::to_string(r.refused) + " messages not written (bad contents)");
    }
    if (!t.complete) {
        problems.push_back("the sender stopped early: " +
                           (t.reason.empty() ? std::string("no reason given") : t.reason));
    }
    if (problems.empty()) {
        r.end = RecordEnd::complete;
        r.message = "complete";
        return;
    }
    r.end = RecordEnd::incomplete;
    r.message = "incomplete: ";
    for (std::size_t k = 0; k < problems.size(); ++k) {
        r.message += (k ? "; " : "") + problems[k];
    }
}

} // namespace

StreamRecorder::StreamRecorder(StreamReceiver& receiver, EventSink& sink,
                               StreamRecorderOptions options)
    : m_receiver(receiver), m_sink(sink), m_options(std::move(options)) {
    if (m_options.silence_timeout.count() <= 0 || m_options.poll_interval.count() <= 0) {
        throw ConfigError("", "stream recorder: silence_timeout and poll_interval must be > 0 ms");
    }
}

RecordResult StreamRecorder::run(const std::atomic<bool>& stop) {
    RecordResult r;
    Session session(m_sink, m_options, r);
    const auto started = Clock::now();
    auto last_message = started;
    bool finished = false;
    try {
        while (!finished) {
            if (stop.load()) {
                r.end = session.open() ? RecordEnd::stopped : RecordEnd::no_hello;
                r.message = "stopped by a signal";
                break;
            }
            const auto now = Clock::now();
            if (session.open() && now - last_message >= m_options.silence_timeout) {
                r.end = RecordEnd::silence;
                r.message = "no message for " + seconds_text(m_options.silence_timeout) +
                            " (the sender died or was stopped before its bye)";
                break;
            }
            if (!session.open() && m_options.hello_timeout.count() >= 0 &&
                now - started >= m_options.hello_timeout) {
                r.end = RecordEnd::no_hello;
                r.message = "no hello within " + seconds_text(m_options.hello_timeout);
                break;
            }
            auto m = m_receiver.receive(m_options.poll_interval);
            if (!m) {
                continue;
            }
            finished = session.handle(*m);
            if (session.ours(m->header)) {
                last_message = Clock::now();
            }
        }
        // Closing tells a lossless sender that everything arrived (after the bye) or, before
        // it, that this recording has stopped: its next send fails at once. Without a hello
        // nobody is recorded and the receiver stays open (the caller may use it again).
        if (finished || session.open()) {
            m_receiver.close();
        }
        if (finished) {
            judge_bye(r);
        } else if (r.end == RecordEnd::no_hello) {
            r.message += "; nothing was recorded";
        }
        if (session.open()) {
            session.finish(r.end == RecordEnd::complete, r.message);
        }
    } catch (const drumbeat::Error& e) {
        m_receiver.close(); // the sender stops at once instead of filling its queue
        r.end = RecordEnd::sink_error;
        r.message = std::string("writing failed: ") + e.what();
        if (session.open()) {
            try {
                session.finish(false, r.message);
            } catch (const drumbeat::Error&) {
                // already reported; the sink keeps the file marked incomplete
            }
        }
    }
    r.rejected = m_receiver.stats().rejected;
    r.last_rejection = m_receiver.stats().last_error;
    return r;
}

std::string summary_line(const RecordResult& r) {
    std::string s = "run " + (r.run_id.empty() ? std::string("(none)") : r.run_id) + ": " +
                    r.message + "; written " + totals_text(r.events, r.frames, r.ledger_rows);
    s += "; rejected " + std::to_string(r.rejected);
    if (r.rejected > 0) {
        s += " (last: " + r.last_rejection + ")";
    }
    s += "; gaps " + std::to_string(r.gaps) + " (" + std::to_string(r.missed) + " messages missed)";
    if (r.refused > 0) {
        s += "; not written " + std::to_string(r.refused);
    }
    if (r.duplicates > 0 || r.late > 0) {
        s += "; duplicates dropped " + std::to_string(r.duplicates) + ", late " +
             std::to_string(r.late);
    }
    if (r.other_runs > 0 || r.other_run_messages > 0) {
        s += "; other runs ignored " + std::to_string(r.other_runs) + " (" +
             std::to_string(r.other_run_messages) + " messages)";
    }
    if (r.before_hello > 0) {
        s += "; before hello " + std::to_string(r.before_hello);
    }
    return s;
}

} // namespace drumbeat::recorder
