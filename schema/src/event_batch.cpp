#include "drumbeat/schema/event_batch.hpp"

#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>

namespace drumbeat::schema {

void EventBatch::validate() const {
    if (!ids.empty() && ids.size() != events.size()) {
        throw SchemaMismatch(
            fmt::format("event batch has {} events but {} id pairs", events.size(), ids.size()));
    }
    for (std::size_t k = 1; k < events.size(); ++k) {
        if (events[k].time < events[k - 1].time) {
            throw SchemaMismatch(fmt::format(
                "event batch is not in time order: event {} at t = {} s follows t = {} s", k,
                events[k].time, events[k - 1].time));
        }
    }
    for (std::size_t k = 0; k < events.size(); ++k) {
        if (static_cast<std::uint8_t>(events[k].kind) > kMaxEventKind) {
            throw SchemaMismatch(
                fmt::format("event {} has unknown kind {}", k, static_cast<int>(events[k].kind)));
        }
    }
}

} // namespace drumbeat::schema
