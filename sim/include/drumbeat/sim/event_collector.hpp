#pragma once
/// @file event_collector.hpp
/// Batches collision events (default 4,096 per batch) and hands them to a recorder::EventSink in
/// time order. Without a sink events are only counted. Totals (count, energy in double before
/// the float conversion of the record) are kept for the ledger and the tests.
#include "drumbeat/recorder/event_sink.hpp"
#include "drumbeat/schema/event_batch.hpp"

#include <cstddef>
#include <cstdint>

namespace drumbeat::sim {

class SimulationCheckpoint;

class EventCollector {
public:
    friend class SimulationCheckpoint; ///< saves and restores the state (simulation_checkpoint.hpp)
    explicit EventCollector(std::size_t batch_size = 4096, bool with_ids = false);

    void set_sink(recorder::EventSink* sink) noexcept { m_sink = sink; }
    [[nodiscard]] recorder::EventSink* sink() const noexcept { return m_sink; }

    /// `energy` is the event's energy in double (J), for the totals.
    void push(const schema::CollisionEvent& event, schema::EventIds ids, double energy);
    /// Hands the pending partial batch to the sink (nothing when empty).
    void flush();

    [[nodiscard]] std::uint64_t count() const noexcept { return m_count; }
    [[nodiscard]] std::uint64_t closed_count() const noexcept { return m_closed; }
    [[nodiscard]] double total_energy() const noexcept { return m_energy; }

private:
    recorder::EventSink* m_sink = nullptr;
    schema::EventBatch m_batch;
    std::size_t m_batch_size;
    bool m_with_ids;
    std::uint64_t m_count = 0;
    std::uint64_t m_closed = 0;
    double m_energy = 0;
};

} // namespace drumbeat::sim
