#pragma once
/// @file event_column_batch.hpp
/// The analysis columns of a batch of events, column by column as they lie in the run file
/// (docs/HDF5_LAYOUT.md): time (s), contact point (m, x y z per event), pair index and total
/// dissipated energy (J). The file reader fills it without converting to 40-byte records, which
/// is what makes replay fast (docs/PERFORMANCE.md, analyzer); events are in time order.
#include "drumbeat/schema/collision_event.hpp"

#include <cstdint>
#include <vector>

namespace drumbeat::schema {

class EventBatch;

class EventColumnBatch {
public:
    std::vector<double> time;       ///< s, non-decreasing
    std::vector<float> position;    ///< m, 3 per event
    std::vector<std::uint8_t> pair; ///< PairTable index
    std::vector<float> energy;      ///< J, the stored total of the three mechanisms

    [[nodiscard]] std::size_t size() const noexcept { return time.size(); }
    [[nodiscard]] bool empty() const noexcept { return time.empty(); }
    void resize(std::size_t n);
    /// Replaces the contents with the analysis columns of `batch` (energy =
    /// CollisionEvent::energy()).
    void assign(const EventBatch& batch);
};

} // namespace drumbeat::schema
