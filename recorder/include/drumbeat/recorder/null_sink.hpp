#pragma once
/// @file null_sink.hpp
/// A sink that counts and discards: the baseline for measuring recording overhead.
#include "drumbeat/recorder/event_sink.hpp"

namespace drumbeat::recorder {

class NullSink final : public EventSink {
public:
    void begin_run(const schema::RunMeta&) override {}
    void write_events(const schema::EventBatch& batch) override { m_events += batch.size(); }
    void write_frame(const schema::Frame&) override { ++m_frames; }
    void write_ledger(const schema::LedgerRecord&) override {}
    void flush() override {}
    void end_run(const RunStatus&) override {}
    [[nodiscard]] std::uint64_t events() const noexcept { return m_events; }
    [[nodiscard]] std::uint64_t frames() const noexcept { return m_frames; }

private:
    std::uint64_t m_events = 0;
    std::uint64_t m_frames = 0;
};

} // namespace drumbeat::recorder
