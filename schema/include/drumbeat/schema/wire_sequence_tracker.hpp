#pragma once
/// @file wire_sequence_tracker.hpp
/// Gap counting for a receiver of a best-effort (PUB/SUB) stream, docs/STREAM_PROTOCOL.md §5.
/// Feed it the header of every message received, in order of arrival. A sequence number k above
/// the expected one means k − expected messages were lost; one below it (a duplicate or a late
/// message) is counted as out of order and changes nothing else. A new run id starts over.
#include "drumbeat/schema/wire_header.hpp"

#include <cstdint>

namespace drumbeat::schema {

class WireSequenceTracker {
public:
    /// Returns the number of messages lost just before this one (0 for the first of a run).
    std::uint64_t observe(const WireHeader& header) noexcept;

    [[nodiscard]] bool started() const noexcept { return m_started; }
    [[nodiscard]] const RunId& run_id() const noexcept { return m_run_id; }
    /// Sequence number of the first message seen of this run (> 0: joined late).
    [[nodiscard]] std::uint64_t first_sequence() const noexcept { return m_first; }
    [[nodiscard]] std::uint64_t received() const noexcept { return m_received; }
    [[nodiscard]] std::uint64_t lost() const noexcept { return m_lost; }
    [[nodiscard]] std::uint64_t out_of_order() const noexcept { return m_out_of_order; }
    /// Runs seen before the current one (run id changes).
    [[nodiscard]] std::uint64_t restarts() const noexcept { return m_restarts; }

private:
    bool m_started = false;
    RunId m_run_id;
    std::uint64_t m_first = 0;
    std::uint64_t m_expected = 0;
    std::uint64_t m_received = 0;
    std::uint64_t m_lost = 0;
    std::uint64_t m_out_of_order = 0;
    std::uint64_t m_restarts = 0;
};

} // namespace drumbeat::schema
