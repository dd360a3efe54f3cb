#include "drumbeat/sim/event_collector.hpp"

#include <algorithm>

namespace drumbeat::sim {

EventCollector::EventCollector(std::size_t batch_size, bool with_ids)
    : m_batch_size(std::max<std::size_t>(batch_size, 1)), m_with_ids(with_ids) {
    m_batch.events.reserve(m_batch_size);
}

void EventCollector::push(const schema::CollisionEvent& event, schema::EventIds ids,
                          double energy) {
    ++m_count;
    if (event.kind == schema::EventKind::closed) {
        ++m_closed;
    }
    m_energy += energy;
    if (m_sink == nullptr) {
        return;
    }
    m_batch.events.push_back(event);
    if (m_with_ids) {
        m_batch.ids.push_back(ids);
    }
    if (m_batch.events.size() >= m_batch_size) {
        flush();
    }
}

void EventCollector::flush() {
    if (m_sink == nullptr || m_batch.empty()) {
        return;
    }
    m_sink->write_events(m_batch);
    m_batch.clear();
}

} // namespace drumbeat::sim
