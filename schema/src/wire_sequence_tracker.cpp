#include "drumbeat/schema/wire_sequence_tracker.hpp"

namespace drumbeat::schema {

std::uint64_t WireSequenceTracker::observe(const WireHeader& header) noexcept {
    if (!m_started || header.run_id != m_run_id) {
        if (m_started) {
            ++m_restarts;
        }
        m_started = true;
        m_run_id = header.run_id;
        m_first = header.sequence;
        m_expected = header.sequence + 1;
        m_received = 1;
        m_lost = 0;
        m_out_of_order = 0;
        return 0;
    }
    ++m_received;
    if (header.sequence < m_expected) {
        ++m_out_of_order;
        return 0;
    }
    const std::uint64_t gap = header.sequence - m_expected;
    m_lost += gap;
    m_expected = header.sequence + 1;
    return gap;
}

} // namespace drumbeat::schema
