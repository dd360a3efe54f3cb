#pragma once
/// @file fan_out_sink.hpp
/// Hands every call to several sinks in order (e.g. `--out` together with one or more
/// `--stream`, docs/DESIGN.md §3 "Fan-out is explicit"). end_run reaches every sink even when one
/// of them throws; the first error is rethrown afterwards.
///
/// When one sink throws from write_events, write_frame, write_ledger or flush (a stream whose
/// receiver stopped, a full disk), every sink is ended at once with `RunStatus{complete = false,
/// reason = the error's text}` — the failed one too, so that it closes what it can (its own
/// error from end_run is swallowed), and a run file written beside a failed stream says why it
/// is incomplete (/meta stop_reason) — and the error is rethrown. Every later call, end_run
/// included, is then a no-op.
#include "drumbeat/recorder/event_sink.hpp"

#include <memory>
#include <string>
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
    template <typename Call>
    void each(Call&& call);
    void fail_all(const std::string& why);

    std::vector<std::unique_ptr<EventSink>> m_sinks;
    bool m_failed = false; ///< ended, after a failure or by end_run
};

} // namespace drumbeat::recorder
