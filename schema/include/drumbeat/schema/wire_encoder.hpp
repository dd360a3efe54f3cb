#pragma once
/// @file wire_encoder.hpp
/// Encodes the five message types of one stream (docs/STREAM_PROTOCOL.md). One encoder per stream:
/// it stamps every message with the stream's run id and the next sequence number (hello is
/// normally 0, then +1 per message of any type, bye last), so a receiver can count gaps.
/// Not thread-safe; the sequence advances only when a message was built.
///
/// Header time range per type: hello [0, 0]; events [first event time, last event time] ([0, 0]
/// when empty); frame [time, time]; ledger [first row time, last row time]; bye [end_time,
/// end_time].
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/ledger_record.hpp"
#include "drumbeat/schema/run_meta.hpp"
#include "drumbeat/schema/wire_format.hpp"
#include "drumbeat/schema/wire_header.hpp"
#include "drumbeat/schema/wire_stream_totals.hpp"

#include <cstdint>
#include <span>

namespace drumbeat::schema {

class WireEncoder {
public:
    explicit WireEncoder(RunId run_id, std::uint64_t first_sequence = 0) noexcept
        : m_run_id(run_id), m_sequence(first_sequence) {}

    /// The full RunMeta as JSON. Throws SchemaMismatch if meta.schema_version is not
    /// kSchemaVersion or meta.run_id is not this stream's run id.
    [[nodiscard]] WireMessage hello(const RunMeta& meta);
    /// Throws SchemaMismatch if ids are neither empty nor one per event, a time is not finite,
    /// times decrease, or a kind is unknown (what the decoder would refuse).
    [[nodiscard]] WireMessage events(const EventBatch& batch);
    /// Throws SchemaMismatch unless position and velocity hold the same multiple of 3 values and
    /// the time is finite. Zero particles is allowed.
    [[nodiscard]] WireMessage frame(const Frame& frame);
    /// One or more rows in time order with finite times; throws SchemaMismatch otherwise.
    [[nodiscard]] WireMessage ledger(std::span<const LedgerRecord> rows);
    /// Throws SchemaMismatch if end_time is not finite.
    [[nodiscard]] WireMessage bye(const StreamTotals& totals);

    [[nodiscard]] std::uint64_t next_sequence() const noexcept { return m_sequence; }
    [[nodiscard]] const RunId& run_id() const noexcept { return m_run_id; }

private:
    /// Builds parts 0 and 1 (checksum zero) and reserves room for `payload_parts` more.
    [[nodiscard]] WireMessage start(WireType type, std::uint16_t flags, double t_begin,
                                    double t_end, std::uint64_t count,
                                    std::size_t payload_parts) const;
    /// Seals the checksum and advances the sequence.
    WireMessage finish(WireMessage message);

    RunId m_run_id;
    std::uint64_t m_sequence;
};

} // namespace drumbeat::schema
