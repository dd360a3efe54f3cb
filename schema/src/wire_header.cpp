#include "drumbeat/schema/wire_header.hpp"

#include "drumbeat/schema/error.hpp"
#include "wire_bytes.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace drumbeat::schema {

using wire_detail::load;
using wire_detail::store;

namespace {

int hex_value(char c) noexcept {
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

} // namespace

RunId RunId::from_hex(std::string_view hex) {
    RunId id;
    bool ok = hex.size() == 2 * id.bytes.size();
    for (std::size_t k = 0; ok && k < id.bytes.size(); ++k) {
        const int hi = hex_value(hex[2 * k]);
        const int lo = hex_value(hex[2 * k + 1]);
        ok = hi >= 0 && lo >= 0;
        id.bytes[k] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    if (!ok) {
        throw SchemaMismatch(
            fmt::format("run id '{}' is not a run id: 32 hex digits (128 bits) are allowed",
                        wire_detail::printable(std::as_bytes(std::span(hex.data(), hex.size())))));
    }
    return id;
}

std::string RunId::to_hex() const {
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    out.reserve(2 * bytes.size());
    for (const std::uint8_t b : bytes) {
        out.push_back(kHex[b >> 4]);
        out.push_back(kHex[b & 0xF]);
    }
    return out;
}

std::array<std::byte, kWireHeaderSize> WireHeader::to_bytes() const {
    std::array<std::byte, kWireHeaderSize> out{};
    std::copy(kWireMagic.begin(), kWireMagic.end(), out.begin() + wire_offset::magic);
    store<std::uint32_t>(out.data() + wire_offset::schema_version, schema_version);
    store<std::uint16_t>(out.data() + wire_offset::type_code, static_cast<std::uint16_t>(type));
    store<std::uint16_t>(out.data() + wire_offset::flags, flags);
    std::memcpy(out.data() + wire_offset::run_id, run_id.bytes.data(), run_id.bytes.size());
    store<std::uint32_t>(out.data() + wire_offset::checksum, checksum);
    store<std::uint64_t>(out.data() + wire_offset::sequence, sequence);
    store<double>(out.data() + wire_offset::t_begin, t_begin);
    store<double>(out.data() + wire_offset::t_end, t_end);
    store<std::uint64_t>(out.data() + wire_offset::count, count);
    return out;
}

WireHeader WireHeader::parse(WirePartView bytes) {
    if (bytes.size() < 8) {
        throw SchemaMismatch(fmt::format(
            "truncated header: part 1 holds {} bytes; a drumbeat message header is {} bytes",
            bytes.size(), kWireHeaderSize));
    }
    if (!std::equal(kWireMagic.begin(), kWireMagic.end(), bytes.begin())) {
        throw SchemaMismatch(
            fmt::format("bad magic '{}' in part 1: a drumbeat message header starts with 'DRMB'",
                        wire_detail::printable(bytes.first(4))));
    }
    WireHeader h;
    h.schema_version = load<std::uint32_t>(bytes.data() + wire_offset::schema_version);
    if (h.schema_version != kSchemaVersion) {
        throw SchemaMismatch(
            fmt::format("message schema version {}; this drumbeat speaks version {}",
                        h.schema_version, kSchemaVersion));
    }
    if (bytes.size() != kWireHeaderSize) {
        throw SchemaMismatch(
            fmt::format("{} header: part 1 holds {} bytes; a schema v{} header is exactly {} bytes",
                        bytes.size() < kWireHeaderSize ? "truncated" : "oversized", bytes.size(),
                        kSchemaVersion, kWireHeaderSize));
    }
    const auto code = load<std::uint16_t>(bytes.data() + wire_offset::type_code);
    const auto type = wire_type_from_code(code);
    if (!type) {
        throw SchemaMismatch(fmt::format(
            "unknown type code {} in the header; schema v{} knows 1 hello, 2 events, 3 frame, "
            "4 ledger, 5 bye",
            code, kSchemaVersion));
    }
    h.type = *type;
    h.flags = load<std::uint16_t>(bytes.data() + wire_offset::flags);
    std::memcpy(h.run_id.bytes.data(), bytes.data() + wire_offset::run_id, h.run_id.bytes.size());
    h.checksum = load<std::uint32_t>(bytes.data() + wire_offset::checksum);
    h.sequence = load<std::uint64_t>(bytes.data() + wire_offset::sequence);
    h.t_begin = load<double>(bytes.data() + wire_offset::t_begin);
    h.t_end = load<double>(bytes.data() + wire_offset::t_end);
    h.count = load<std::uint64_t>(bytes.data() + wire_offset::count);
    return h;
}

} // namespace drumbeat::schema
