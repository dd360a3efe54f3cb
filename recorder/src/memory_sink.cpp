#include "drumbeat/recorder/memory_sink.hpp"

#include "drumbeat/schema/error.hpp"

namespace drumbeat::recorder {

void MemorySink::begin_run(const schema::RunMeta& meta) {
    m_meta = meta;
    m_events.clear();
    m_frames.clear();
    m_ledger.clear();
    m_status.reset();
}

void MemorySink::write_events(const schema::EventBatch& batch) {
    batch.validate();
    if (!m_events.empty() && !batch.empty() &&
        batch.events.front().time < m_events.events.back().time) {
        throw SchemaMismatch("MemorySink: batch starts before the previous batch ended");
    }
    if (!m_events.empty() && batch.has_ids() != m_events.has_ids()) {
        throw SchemaMismatch("MemorySink: batches disagree on whether ids are present");
    }
    m_events.events.insert(m_events.events.end(), batch.events.begin(), batch.events.end());
    m_events.ids.insert(m_events.ids.end(), batch.ids.begin(), batch.ids.end());
}

} // namespace drumbeat::recorder
