#include "drumbeat/schema/event_column_batch.hpp"

#include "drumbeat/schema/event_batch.hpp"

#include <cstring>

namespace drumbeat::schema {

void EventColumnBatch::resize(std::size_t n) {
    time.resize(n);
    position.resize(3 * n);
    pair.resize(n);
    energy.resize(n);
}

void EventColumnBatch::assign(const EventBatch& batch) {
    const std::size_t n = batch.size();
    resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const CollisionEvent& e = batch.events[k];
        time[k] = e.time;
        std::memcpy(&position[3 * k], e.position, 3 * sizeof(float));
        pair[k] = e.pair;
        energy[k] = e.energy();
    }
}

} // namespace drumbeat::schema
