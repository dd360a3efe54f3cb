#include "drumbeat/schema/wire_encoder.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_checksum.hpp"
#include "wire_bytes.hpp"

#include <cmath>
#include <cstring>
#include <fmt/format.h>

namespace drumbeat::schema {

using wire_detail::store;

namespace {

WirePart text_part(std::string_view text) {
    WirePart part(text.size());
    if (!text.empty()) {
        std::memcpy(part.data(), text.data(), text.size());
    }
    return part;
}

} // namespace

WireMessage WireEncoder::start(WireType type, std::uint16_t flags, double t_begin, double t_end,
                               std::uint64_t count, std::size_t payload_parts) const {
    WireHeader h;
    h.type = type;
    h.flags = flags;
    h.run_id = m_run_id;
    h.sequence = m_sequence;
    h.t_begin = t_begin;
    h.t_end = t_end;
    h.count = count;
    const auto bytes = h.to_bytes();
    WireMessage message;
    message.reserve(2 + payload_parts);
    message.push_back(text_part(wire_type_name(type)));
    message.emplace_back(bytes.begin(), bytes.end());
    return message;
}

WireMessage WireEncoder::finish(WireMessage message) {
    WireChecksum::seal(message);
    ++m_sequence;
    return message;
}

WireMessage WireEncoder::hello(const RunMeta& meta) {
    if (meta.schema_version != kSchemaVersion) {
        throw SchemaMismatch(
            fmt::format("hello: RunMeta schema version {}; this drumbeat speaks version {}",
                        meta.schema_version, kSchemaVersion));
    }
    if (RunId::from_hex(meta.run_id) != m_run_id) {
        throw SchemaMismatch(fmt::format("hello: RunMeta run id {} differs from the stream's {}",
                                         meta.run_id, m_run_id.to_hex()));
    }
    WireMessage message = start(WireType::hello, 0, 0.0, 0.0, 1, 1);
    std::string json;
    try {
        json = run_meta_to_json(meta).dump();
    } catch (const nlohmann::json::exception& e) {
        // dump() refuses strings that are not valid UTF-8 (names, scene text).
        throw SchemaMismatch(fmt::format("hello: RunMeta cannot be written as JSON: {}", e.what()));
    }
    message.push_back(text_part(json));
    return finish(std::move(message));
}

WireMessage WireEncoder::events(const EventBatch& batch) {
    const std::size_t n = batch.size();
    if (batch.has_ids() && batch.ids.size() != n) {
        throw SchemaMismatch(
            fmt::format("events: batch has {} events but {} id pairs", n, batch.ids.size()));
    }
    WirePart time(8 * n), position(12 * n), pair(n), e_normal(4 * n), e_tangential(4 * n),
        e_rolling(4 * n), impact(4 * n), kind(n);
    double previous = -HUGE_VAL;
    for (std::size_t k = 0; k < n; ++k) {
        const CollisionEvent& e = batch.events[k];
        if (!std::isfinite(e.time) || e.time < previous) {
            throw SchemaMismatch(fmt::format(
                "events: event {} at t = {} s is not finite or not in time order (previous "
                "t = {} s)",
                k, e.time, previous));
        }
        if (static_cast<std::uint8_t>(e.kind) > kMaxEventKind) {
            throw SchemaMismatch(
                fmt::format("events: event {} has unknown kind {}", k, static_cast<int>(e.kind)));
        }
        previous = e.time;
        store<double>(time.data() + 8 * k, e.time);
        std::memcpy(position.data() + 12 * k, e.position, 12);
        pair[k] = std::byte{e.pair};
        store<float>(e_normal.data() + 4 * k, e.energy_normal);
        store<float>(e_tangential.data() + 4 * k, e.energy_tangential);
        store<float>(e_rolling.data() + 4 * k, e.energy_rolling);
        store<float>(impact.data() + 4 * k, e.impact_speed);
        kind[k] = static_cast<std::byte>(e.kind);
    }
    const bool ids = batch.has_ids();
    const double t0 = n == 0 ? 0.0 : batch.events.front().time;
    const double t1 = n == 0 ? 0.0 : batch.events.back().time;
    WireMessage message = start(WireType::events, ids ? kWireFlagHasIds : std::uint16_t{0}, t0, t1,
                                n, kWireEventColumns.size() + (ids ? 1 : 0));
    message.push_back(std::move(time));
    message.push_back(std::move(position));
    message.push_back(std::move(pair));
    message.push_back(std::move(e_normal));
    message.push_back(std::move(e_tangential));
    message.push_back(std::move(e_rolling));
    message.push_back(std::move(impact));
    message.push_back(std::move(kind));
    if (ids) {
        WirePart id_part(8 * n);
        for (std::size_t k = 0; k < n; ++k) {
            store<std::uint32_t>(id_part.data() + 8 * k, batch.ids[k].first);
            store<std::uint32_t>(id_part.data() + 8 * k + 4, batch.ids[k].second);
        }
        message.push_back(std::move(id_part));
    }
    return finish(std::move(message));
}

WireMessage WireEncoder::frame(const Frame& frame) {
    if (frame.position.size() % 3 != 0 || frame.velocity.size() != frame.position.size()) {
        throw SchemaMismatch(
            fmt::format("frame: {} position and {} velocity values; both must hold 3 per particle",
                        frame.position.size(), frame.velocity.size()));
    }
    if (!std::isfinite(frame.time)) {
        throw SchemaMismatch(fmt::format("frame: time {} is not finite", frame.time));
    }
    const std::size_t n = frame.particle_count();
    WireMessage message = start(WireType::frame, 0, frame.time, frame.time, n, 3);
    WirePart time(8);
    store<double>(time.data(), frame.time);
    message.push_back(std::move(time));
    for (const std::vector<float>* column : {&frame.position, &frame.velocity}) {
        WirePart part(4 * column->size());
        if (!column->empty()) {
            std::memcpy(part.data(), column->data(), part.size());
        }
        message.push_back(std::move(part));
    }
    return finish(std::move(message));
}

WireMessage WireEncoder::ledger(std::span<const LedgerRecord> rows) {
    if (rows.empty()) {
        throw SchemaMismatch("ledger: a ledger message carries one or more rows, got none");
    }
    for (std::size_t k = 0; k < rows.size(); ++k) {
        if (!std::isfinite(rows[k].time) || (k > 0 && rows[k].time < rows[k - 1].time)) {
            throw SchemaMismatch(fmt::format(
                "ledger: row {} at t = {} s is not finite or not in time order", k, rows[k].time));
        }
    }
    const std::size_t n = rows.size();
    WireMessage message =
        start(WireType::ledger, 0, rows.front().time, rows.back().time, n, kLedgerColumns.size());
    for (std::size_t c = 0; c < kLedgerColumns.size(); ++c) {
        WirePart part(8 * n);
        for (std::size_t k = 0; k < n; ++k) {
            store<double>(part.data() + 8 * k, rows[k].*wire_detail::kLedgerMembers[c]);
        }
        message.push_back(std::move(part));
    }
    return finish(std::move(message));
}

WireMessage WireEncoder::bye(const StreamTotals& totals) {
    if (!std::isfinite(totals.end_time)) {
        throw SchemaMismatch(fmt::format("bye: end time {} is not finite", totals.end_time));
    }
    WireMessage message = start(WireType::bye, 0, totals.end_time, totals.end_time, 1, 2);
    WirePart part(kWireByeTotalsSize);
    store<std::uint64_t>(part.data() + 0, totals.events);
    store<std::uint64_t>(part.data() + 8, totals.frames);
    store<std::uint64_t>(part.data() + 16, totals.ledger_rows);
    store<double>(part.data() + 24, totals.end_time);
    part[32] = std::byte{totals.complete ? std::uint8_t{1} : std::uint8_t{0}};
    message.push_back(std::move(part));
    message.push_back(text_part(totals.reason));
    return finish(std::move(message));
}

} // namespace drumbeat::schema
