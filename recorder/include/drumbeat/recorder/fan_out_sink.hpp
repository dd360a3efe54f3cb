#pragma once
/// @file fan_out_sink.hpp
/// Hands every call to several sinks in order (e.g. `--out` together with one or more
/// `--stream`, DESIGN §3 "Fan-out is explicit"). end_run reaches every sink even when one of them
/// throws; the first error is rethrown afterwards.
#include "drumbeat/recorder/event_sink.hpp"

#include <memory>
#include <vector>

namespace drumbeat::recorder {

class FanOutSink final : public EventSink {
public:
    void add(std::unique_ptr<EventSink> sink) { m_sinks.push_back(std::move(sink)); }
    [[nodiscard]] std::size_t size() const noexcept { return m_sinks.size(); }

    void begin_run(const schema::RunMeta& meta) override;
    void write_events(const schema::EventBatch& batch) override;
    void write_frame(const schema::Frame& frame) override;
    void write_ledger(const schema::LedgerRecord& row) override;
    void flush() override;
    void end_run(const RunStatus& status) override;

private:
    std::vector<std::unique_ptr<EventSink>> m_sinks;
};

} // namespace drumbeat::recorder
