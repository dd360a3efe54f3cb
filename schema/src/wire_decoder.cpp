#include "drumbeat/schema/wire_decoder.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/json_text.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "drumbeat/schema/wire_checksum.hpp"
#include "wire_bytes.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <string_view>

namespace drumbeat::schema {

using wire_detail::load;

namespace {

std::size_t expected_parts(WireType type, bool has_ids) noexcept {
    switch (type) {
    case WireType::hello:
        return 3;
    case WireType::events:
        return 2 + kWireEventColumns.size() + (has_ids ? 1 : 0);
    case WireType::frame:
        return 2 + kWireFrameColumns.size();
    case WireType::ledger:
        return 2 + kLedgerColumns.size();
    case WireType::bye:
        return 4;
    }
    return 0;
}

void check_count(WireType type, std::uint64_t count, std::uint64_t limit, const char* what) {
    if (count > limit) {
        throw SchemaMismatch(
            fmt::format("{} message: {} count {} above the limit of {} per message",
                        wire_type_name(type), what, count, limit));
    }
}

/// Checks that a column part holds count × width bytes.
void check_column(WireType type, std::string_view column, WirePartView part, std::uint64_t count,
                  std::size_t width) {
    const auto expected = wire_detail::checked_mul(count, width);
    if (!expected || part.size() != *expected) {
        throw SchemaMismatch(
            fmt::format("{} message: column '{}' holds {} bytes; {} records of {} bytes need {}",
                        wire_type_name(type), column, part.size(), count, width,
                        expected ? fmt::format("{}", *expected) : std::string("more than memory")));
    }
}

void check_time(WireType type, std::size_t k, double t, double previous) {
    if (!std::isfinite(t)) {
        throw SchemaMismatch(
            fmt::format("{} message: record {} has time {} (NaN or infinite); times must be finite",
                        wire_type_name(type), k, t));
    }
    if (t < previous) {
        throw SchemaMismatch(fmt::format(
            "{} message: records not in time order: record {} at t = {} s follows t = {} s",
            wire_type_name(type), k, t, previous));
    }
}

void check_range(const WireHeader& h, double first, double last) {
    if (h.t_begin != first || h.t_end != last) {
        throw SchemaMismatch(fmt::format(
            "{} message: header time range [{}, {}] disagrees with the records' [{}, {}]",
            wire_type_name(h.type), h.t_begin, h.t_end, first, last));
    }
}

std::string_view as_text(WirePartView part) noexcept {
    return {reinterpret_cast<const char*>(part.data()), part.size()};
}

HelloMessage decode_hello(const WireHeader& h, std::span<const WirePartView> cols,
                          const WireLimits& limits) {
    if (h.count != 1) {
        throw SchemaMismatch(
            fmt::format("hello message: count {}; a hello carries 1 meta record", h.count));
    }
    check_range(h, 0.0, 0.0);
    if (cols[0].size() > limits.max_hello_bytes) {
        throw SchemaMismatch(
            fmt::format("hello message: meta JSON of {} bytes above the limit of {} bytes",
                        cols[0].size(), limits.max_hello_bytes));
    }
    nlohmann::json json;
    try {
        // Depth-limited (a deeply nested hello would overflow the stack of whatever walks it)
        // and duplicate keys refused, as for every JSON the project reads.
        json = parse_json_text(as_text(cols[0]), "meta JSON");
    } catch (const JsonTextError& e) {
        throw SchemaMismatch(fmt::format("hello message: {}", e.what()));
    } catch (const nlohmann::json::exception& e) {
        // parse_json_text lets a few parser errors through (a number out of range: 1e309).
        throw SchemaMismatch(fmt::format("hello message: meta JSON: not valid JSON: {}", e.what()));
    }
    HelloMessage out{run_meta_from_json(json)};
    if (RunId::from_hex(out.meta.run_id) != h.run_id) {
        throw SchemaMismatch(
            fmt::format("hello message: meta run id {} disagrees with the header's run id {}",
                        out.meta.run_id, h.run_id.to_hex()));
    }
    return out;
}

EventsMessage decode_events(const WireHeader& h, std::span<const WirePartView> cols,
                            const WireLimits& limits) {
    check_count(h.type, h.count, limits.max_events, "event");
    for (std::size_t c = 0; c < kWireEventColumns.size(); ++c) {
        check_column(h.type, kWireEventColumns[c].name, cols[c], h.count,
                     kWireEventColumns[c].width);
    }
    if (h.has_ids()) {
        check_column(h.type, kWireEventIdsColumn.name, cols[kWireEventColumns.size()], h.count,
                     kWireEventIdsColumn.width);
    }
    const auto n = static_cast<std::size_t>(h.count);
    EventsMessage out;
    out.batch.events.resize(n);
    const std::byte* time = cols[0].data();
    const std::byte* position = cols[1].data();
    const std::byte* pair = cols[2].data();
    const std::byte* e_normal = cols[3].data();
    const std::byte* e_tangential = cols[4].data();
    const std::byte* e_rolling = cols[5].data();
    const std::byte* impact = cols[6].data();
    const std::byte* kind = cols[7].data();
    double previous = -HUGE_VAL;
    for (std::size_t k = 0; k < n; ++k) {
        CollisionEvent& e = out.batch.events[k];
        e.time = load<double>(time + 8 * k);
        check_time(h.type, k, e.time, previous);
        previous = e.time;
        std::memcpy(e.position, position + 12 * k, 12);
        e.pair = static_cast<std::uint8_t>(pair[k]);
        e.energy_normal = load<float>(e_normal + 4 * k);
        e.energy_tangential = load<float>(e_tangential + 4 * k);
        e.energy_rolling = load<float>(e_rolling + 4 * k);
        e.impact_speed = load<float>(impact + 4 * k);
        const auto kind_value = static_cast<std::uint8_t>(kind[k]);
        if (kind_value > kMaxEventKind) {
            throw SchemaMismatch(fmt::format(
                "events message: event {} has invalid kind {}; 0 closed and 1 segment are allowed",
                k, kind_value));
        }
        e.kind = static_cast<EventKind>(kind_value);
        e.reserved[0] = 0;
        e.reserved[1] = 0;
    }
    if (n == 0) {
        check_range(h, 0.0, 0.0);
    } else {
        check_range(h, out.batch.events.front().time, out.batch.events.back().time);
    }
    if (h.has_ids()) {
        const std::byte* ids = cols[kWireEventColumns.size()].data();
        out.batch.ids.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
            out.batch.ids[k].first = load<std::uint32_t>(ids + 8 * k);
            out.batch.ids[k].second = load<std::uint32_t>(ids + 8 * k + 4);
        }
    }
    return out;
}

FrameMessage decode_frame(const WireHeader& h, std::span<const WirePartView> cols,
                          const WireLimits& limits) {
    check_count(h.type, h.count, limits.max_particles, "particle");
    check_column(h.type, kWireFrameColumns[0].name, cols[0], 1, kWireFrameColumns[0].width);
    for (std::size_t c = 1; c < kWireFrameColumns.size(); ++c) {
        check_column(h.type, kWireFrameColumns[c].name, cols[c], h.count,
                     kWireFrameColumns[c].width);
    }
    FrameMessage out;
    out.frame.time = load<double>(cols[0].data());
    check_time(h.type, 0, out.frame.time, -HUGE_VAL);
    check_range(h, out.frame.time, out.frame.time);
    const auto values = static_cast<std::size_t>(3 * h.count);
    for (auto [column, part] :
         {std::pair{&out.frame.position, cols[1]}, std::pair{&out.frame.velocity, cols[2]}}) {
        column->resize(values);
        if (values != 0) {
            std::memcpy(column->data(), part.data(), part.size());
        }
    }
    return out;
}

LedgerMessage decode_ledger(const WireHeader& h, std::span<const WirePartView> cols,
                            const WireLimits& limits) {
    if (h.count == 0) {
        throw SchemaMismatch("ledger message: count 0; a ledger message carries one or more rows");
    }
    check_count(h.type, h.count, limits.max_ledger_rows, "row");
    for (std::size_t c = 0; c < kLedgerColumns.size(); ++c) {
        check_column(h.type, kLedgerColumns[c], cols[c], h.count, sizeof(double));
    }
    const auto n = static_cast<std::size_t>(h.count);
    LedgerMessage out;
    out.rows.resize(n);
    for (std::size_t c = 0; c < kLedgerColumns.size(); ++c) {
        for (std::size_t k = 0; k < n; ++k) {
            out.rows[k].*wire_detail::kLedgerMembers[c] = load<double>(cols[c].data() + 8 * k);
        }
    }
    for (std::size_t k = 0; k < n; ++k) {
        check_time(h.type, k, out.rows[k].time, k == 0 ? -HUGE_VAL : out.rows[k - 1].time);
    }
    check_range(h, out.rows.front().time, out.rows.back().time);
    return out;
}

ByeMessage decode_bye(const WireHeader& h, std::span<const WirePartView> cols,
                      const WireLimits& limits) {
    if (h.count != 1) {
        throw SchemaMismatch(
            fmt::format("bye message: count {}; a bye carries 1 totals record", h.count));
    }
    check_column(h.type, "totals", cols[0], 1, kWireByeTotalsSize);
    if (cols[1].size() > limits.max_reason_bytes) {
        throw SchemaMismatch(fmt::format("bye message: reason of {} bytes above the limit of {}",
                                         cols[1].size(), limits.max_reason_bytes));
    }
    const std::byte* p = cols[0].data();
    ByeMessage out;
    out.totals.events = load<std::uint64_t>(p + 0);
    out.totals.frames = load<std::uint64_t>(p + 8);
    out.totals.ledger_rows = load<std::uint64_t>(p + 16);
    out.totals.end_time = load<double>(p + 24);
    const auto complete = static_cast<std::uint8_t>(p[32]);
    if (complete > 1) {
        throw SchemaMismatch(fmt::format(
            "bye message: complete flag {}; 0 (incomplete) or 1 (complete) is allowed", complete));
    }
    out.totals.complete = complete == 1;
    check_time(h.type, 0, out.totals.end_time, -HUGE_VAL);
    check_range(h, out.totals.end_time, out.totals.end_time);
    out.totals.reason = std::string(as_text(cols[1]));
    return out;
}

} // namespace

DecodedMessage WireDecoder::decode(std::span<const WirePartView> parts) const {
    if (parts.size() < 2 || parts.size() > kWireMaxParts) {
        throw SchemaMismatch(fmt::format(
            "message has {} parts; a drumbeat message has 3 to {} (type name, header, columns)",
            parts.size(), kWireMaxParts));
    }
    const WireHeader h = WireHeader::parse(parts[1]);
    const auto named = wire_type_from_name(as_text(parts[0]));
    if (!named) {
        throw SchemaMismatch(fmt::format(
            "unknown type name '{}' in part 0; hello, events, frame, ledger and bye are allowed",
            wire_detail::printable(parts[0])));
    }
    if (*named != h.type) {
        throw SchemaMismatch(fmt::format(
            "type name '{}' in part 0 disagrees with header type code {} ({})",
            wire_type_name(*named), static_cast<unsigned>(h.type), wire_type_name(h.type)));
    }
    const std::uint16_t allowed = h.type == WireType::events ? kWireFlagHasIds : std::uint16_t{0};
    if ((h.flags & ~allowed) != 0) {
        throw SchemaMismatch(fmt::format("{} message: unknown flags 0x{:04x}; allowed 0x{:04x}",
                                         wire_type_name(h.type), h.flags, allowed));
    }
    const std::size_t expected = expected_parts(h.type, h.has_ids());
    if (parts.size() != expected) {
        throw SchemaMismatch(fmt::format(
            "{} message has {} parts; {} expected{}", wire_type_name(h.type), parts.size(),
            expected,
            h.type == WireType::events ? (h.has_ids() ? " (with ids)" : " (without ids)") : ""));
    }
    const auto payload = parts.subspan(2);
    const std::uint32_t crc = WireChecksum::of_message(parts[1], payload);
    if (crc != h.checksum) {
        throw SchemaMismatch(fmt::format(
            "{} message {}: checksum mismatch: header says 0x{:08x}, contents give 0x{:08x} "
            "(corrupted in transit)",
            wire_type_name(h.type), h.sequence, h.checksum, crc));
    }
    switch (h.type) {
    case WireType::hello:
        return {h, decode_hello(h, payload, m_limits)};
    case WireType::events:
        return {h, decode_events(h, payload, m_limits)};
    case WireType::frame:
        return {h, decode_frame(h, payload, m_limits)};
    case WireType::ledger:
        return {h, decode_ledger(h, payload, m_limits)};
    case WireType::bye:
        return {h, decode_bye(h, payload, m_limits)};
    }
    throw InternalError("wire decoder: unhandled message type");
}

DecodedMessage WireDecoder::decode(const WireMessage& parts) const {
    if (parts.size() > kWireMaxParts) {
        throw SchemaMismatch(fmt::format(
            "message has {} parts; a drumbeat message has 3 to {} (type name, header, columns)",
            parts.size(), kWireMaxParts));
    }
    std::array<WirePartView, kWireMaxParts> views{};
    for (std::size_t k = 0; k < parts.size(); ++k) {
        views[k] = parts[k];
    }
    return decode(std::span<const WirePartView>(views.data(), parts.size()));
}

} // namespace drumbeat::schema
