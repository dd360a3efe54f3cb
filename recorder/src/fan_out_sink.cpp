#include "drumbeat/recorder/fan_out_sink.hpp"

#include <exception>

namespace drumbeat::recorder {

void FanOutSink::begin_run(const schema::RunMeta& meta) {
    for (auto& s : m_sinks) {
        s->begin_run(meta);
    }
}

void FanOutSink::write_events(const schema::EventBatch& batch) {
    for (auto& s : m_sinks) {
        s->write_events(batch);
    }
}

void FanOutSink::write_frame(const schema::Frame& frame) {
    for (auto& s : m_sinks) {
        s->write_frame(frame);
    }
}

void FanOutSink::write_ledger(const schema::LedgerRecord& row) {
    for (auto& s : m_sinks) {
        s->write_ledger(row);
    }
}

void FanOutSink::flush() {
    for (auto& s : m_sinks) {
        s->flush();
    }
}

void FanOutSink::end_run(const RunStatus& status) {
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
