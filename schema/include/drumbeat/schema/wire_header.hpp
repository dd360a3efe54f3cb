#pragma once
/// @file wire_header.hpp
/// The fixed 64-byte header of every stream message (part 1), and the 128-bit run id it carries.
///
/// Layout (little endian, offsets in bytes; see wire_offset and docs/STREAM_PROTOCOL.md §2):
///    0  magic "DRMB"        4  u32 schema version   8  u16 type code   10  u16 flags
///   12  run id (16 bytes)  28  u32 CRC-32 checksum 32  u64 sequence   40  f64 t_begin
///   48  f64 t_end          56  u64 count
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_format.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace drumbeat::schema {

/// A run id: 16 bytes on the wire, 32 lowercase hex digits in RunMeta::run_id and in files.
struct RunId {
    std::array<std::uint8_t, 16> bytes{};

    /// Parses exactly 32 hex digits (either case); throws SchemaMismatch otherwise.
    [[nodiscard]] static RunId from_hex(std::string_view hex);
    /// 32 lowercase hex digits.
    [[nodiscard]] std::string to_hex() const;

    friend bool operator==(const RunId&, const RunId&) = default;
};

struct WireHeader {
    std::uint32_t schema_version = kSchemaVersion;
    WireType type = WireType::hello;
    std::uint16_t flags = 0;
    RunId run_id;
    std::uint32_t checksum = 0; ///< CRC-32 (WireChecksum) of the message, this field excluded
    std::uint64_t sequence = 0; ///< per stream, 0 for hello, +1 per message, whatever its type
    double t_begin = 0;         ///< s, first record's time (see docs for each type)
    double t_end = 0;           ///< s, last record's time
    std::uint64_t count = 0;    ///< records in the message (events, particles, ledger rows, 1)

    [[nodiscard]] bool has_ids() const noexcept { return (flags & kWireFlagHasIds) != 0; }

    /// The 64 header bytes.
    [[nodiscard]] std::array<std::byte, kWireHeaderSize> to_bytes() const;

    /// Reads a header part. Checks, in this order: at least 8 bytes, magic, schema version, exactly
    /// 64 bytes, a known type code. Throws SchemaMismatch naming what is wrong.
    [[nodiscard]] static WireHeader parse(WirePartView bytes);
};

} // namespace drumbeat::schema
