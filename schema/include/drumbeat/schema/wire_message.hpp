#pragma once
/// @file wire_message.hpp
/// A decoded stream message: its header and one of the five payload types.
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/ledger_record.hpp"
#include "drumbeat/schema/run_meta.hpp"
#include "drumbeat/schema/wire_header.hpp"
#include "drumbeat/schema/wire_stream_totals.hpp"

#include <variant>
#include <vector>

namespace drumbeat::schema {

struct HelloMessage {
    RunMeta meta;
};
struct EventsMessage {
    EventBatch batch; ///< reserved bytes of every event are zero
};
struct FrameMessage {
    Frame frame;
};
struct LedgerMessage {
    std::vector<LedgerRecord> rows; ///< one or more, in time order
};
struct ByeMessage {
    StreamTotals totals;
};

using WireBody = std::variant<HelloMessage, EventsMessage, FrameMessage, LedgerMessage, ByeMessage>;

struct DecodedMessage {
    WireHeader header;
    WireBody body;

    [[nodiscard]] WireType type() const noexcept { return header.type; }
};

} // namespace drumbeat::schema
