#include "drumbeat/recorder/fan_out_sink.hpp"

#include <exception>

namespace drumbeat::recorder {

namespace {

/// The text of the exception being handled (for the reason of the other sinks' end_run).
std::string current_error_text() {
    try {
        throw;
    } catch (const std::exception& e) {
        return e.what();
    } catch (...) {
        return "unknown error";
    }
}

} // namespace

template <typename Call>
void FanOutSink::each(Call&& call) {
    if (m_failed) {
        return; // ended after an earlier failure; that error was thrown then
    }
    for (auto& s : m_sinks) {
        try {
            call(*s);
        } catch (...) {
            fail_all(current_error_text());
            throw;
        }
    }
}

void FanOutSink::fail_all(const std::string& why) {
    m_failed = true;
    RunStatus status;
    status.complete = false;
    status.reason = why;
    for (auto& s : m_sinks) {
        try {
            s->end_run(status); // the failed sink too: it closes what it can
        } catch (...) {         // NOLINT(bugprone-empty-catch): the first error is the one reported
        }
    }
}

void FanOutSink::begin_run(const schema::RunMeta& meta) {
    // Not through each(): a sink that failed to begin has no run to end.
    for (auto& s : m_sinks) {
        s->begin_run(meta);
    }
}

void FanOutSink::write_events(const schema::EventBatch& batch) {
    each([&](EventSink& s) { s.write_events(batch); });
}

void FanOutSink::write_frame(const schema::Frame& frame) {
    each([&](EventSink& s) { s.write_frame(frame); });
}

void FanOutSink::write_ledger(const schema::LedgerRecord& row) {
    each([&](EventSink& s) { s.write_ledger(row); });
}

void FanOutSink::flush() {
    each([](EventSink& s) { s.flush(); });
}

void FanOutSink::end_run(const RunStatus& status) {
    if (m_failed) {
        return;
    }
    m_failed = true; // ended: nothing follows
    std::exception_ptr first;
    for (auto& s : m_sinks) {
        try {
            s->end_run(status);
        } catch (...) {
            if (!first) {
                first = std::current_exception();
            }
        }
    }
    if (first) {
        std::rethrow_exception(first);
    }
}

} // namespace drumbeat::recorder
