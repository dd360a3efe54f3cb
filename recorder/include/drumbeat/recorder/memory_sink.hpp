#pragma once
/// @file memory_sink.hpp
/// A sink that keeps everything in memory: for tests and for in-process analysis.
#include "drumbeat/recorder/event_sink.hpp"

#include <optional>
#include <vector>

namespace drumbeat::recorder {

class MemorySink final : public EventSink {
public:
    void begin_run(const schema::RunMeta& meta) override;
    void write_events(const schema::EventBatch& batch) override;
    void write_frame(const schema::Frame& frame) override { m_frames.push_back(frame); }
    void write_ledger(const schema::LedgerRecord& row) override { m_ledger.push_back(row); }
    void flush() override {}
    void end_run(const RunStatus& status) override { m_status = status; }

    [[nodiscard]] const schema::RunMeta& meta() const noexcept { return m_meta; }
    [[nodiscard]] const schema::EventBatch& events() const noexcept { return m_events; }
    [[nodiscard]] const std::vector<schema::Frame>& frames() const noexcept { return m_frames; }
    [[nodiscard]] const std::vector<schema::LedgerRecord>& ledger() const noexcept {
        return m_ledger;
    }
    [[nodiscard]] const std::optional<RunStatus>& status() const noexcept { return m_status; }

private:
    schema::RunMeta m_meta;
    schema::EventBatch m_events;
    std::vector<schema::Frame> m_frames;
    std::vector<schema::LedgerRecord> m_ledger;
    std::optional<RunStatus> m_status;
};

} // namespace drumbeat::recorder
