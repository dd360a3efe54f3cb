#pragma once
/// @file event_batch.hpp
/// A batch of events in time order, the unit handed to sinks, written to HDF5 and sent on the
/// wire. Ids are optional: either empty or exactly one entry per event.
#include "drumbeat/schema/collision_event.hpp"

#include <vector>

namespace drumbeat::schema {

class EventBatch {
public:
    std::vector<CollisionEvent> events;
    std::vector<EventIds> ids; ///< empty, or events.size() entries

    [[nodiscard]] std::size_t size() const noexcept { return events.size(); }
    [[nodiscard]] bool empty() const noexcept { return events.empty(); }
    [[nodiscard]] bool has_ids() const noexcept { return !ids.empty(); }
    void clear() noexcept {
        events.clear();
        ids.clear();
    }
    /// Throws SchemaMismatch if ids are neither empty nor one per event, or times decrease.
    void validate() const;
};

} // namespace drumbeat::schema
