#pragma once
/// @file wire_format.hpp
/// Constants of the stream-message format, schema v1 (docs/DESIGN.md §3 "Stream protocol"; the
/// byte-by-byte layout is in docs/STREAM_PROTOCOL.md).
///
/// A message is a vector of parts (each a byte string; the recorder maps them onto one ZeroMQ
/// multipart message, this codec knows nothing of sockets):
///   part 0   the type name in ASCII ("hello", "events", "frame", "ledger", "bye"), no terminator,
///            so that a SUB socket can subscribe by prefix;
///   part 1   the fixed 64-byte little-endian header (WireHeader);
///   part 2.. one part per column of the payload, in the order given below.
/// All multi-byte values are little endian; the codec copies them with memcpy and refuses to
/// compile on a big-endian host.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace drumbeat::schema {

static_assert(std::endian::native == std::endian::little,
              "the drumbeat wire codec copies little-endian values with memcpy: add byte swaps "
              "before porting to a big-endian host");

using WirePart = std::vector<std::byte>;         ///< one part of a message (owning)
using WireMessage = std::vector<WirePart>;       ///< a whole message, parts in order
using WirePartView = std::span<const std::byte>; ///< a part seen in place (e.g. a zmq frame)

/// Message types; the value is the u16 type code of the header.
enum class WireType : std::uint16_t { hello = 1, events = 2, frame = 3, ledger = 4, bye = 5 };

/// "DRMB", the first four bytes of every header.
inline constexpr std::array<std::byte, 4> kWireMagic = {std::byte{'D'}, std::byte{'R'},
                                                        std::byte{'M'}, std::byte{'B'}};

inline constexpr std::size_t kWireHeaderSize = 64;
/// Most parts a message of schema v1 can have (events with ids: 11); anything above is refused
/// before a part is looked at.
inline constexpr std::size_t kWireMaxParts = 16;

/// Header flag bits. Only `events` messages may set a flag (has_ids); all other bits are reserved
/// and must be zero in v1.
inline constexpr std::uint16_t kWireFlagHasIds = 0x0001;

/// Byte offsets of the header fields (docs/STREAM_PROTOCOL.md §2). Every field is naturally
/// aligned within the 64 bytes.
namespace wire_offset {
inline constexpr std::size_t magic = 0;          // 4 bytes "DRMB"
inline constexpr std::size_t schema_version = 4; // u32
inline constexpr std::size_t type_code = 8;      // u16
inline constexpr std::size_t flags = 10;         // u16
inline constexpr std::size_t run_id = 12;        // 16 bytes
inline constexpr std::size_t checksum = 28;      // u32 CRC-32
inline constexpr std::size_t sequence = 32;      // u64
inline constexpr std::size_t t_begin = 40;       // f64
inline constexpr std::size_t t_end = 48;         // f64
inline constexpr std::size_t count = 56;         // u64
} // namespace wire_offset

/// One payload column: its name (as in HDF5 /events/<name>) and its size per record in bytes.
struct WireColumn {
    std::string_view name;
    std::size_t width;
};

/// `events` payload, parts 2..9 (+ part 10 `ids`, u4 x 2 per event, when kWireFlagHasIds is set).
inline constexpr std::array<WireColumn, 8> kWireEventColumns = {{{"time", 8},
                                                                 {"position", 12},
                                                                 {"pair", 1},
                                                                 {"energy_normal", 4},
                                                                 {"energy_tangential", 4},
                                                                 {"energy_rolling", 4},
                                                                 {"impact_speed", 4},
                                                                 {"kind", 1}}};
inline constexpr WireColumn kWireEventIdsColumn = {"ids", 8};

/// `frame` payload, parts 2..4; count = particles (time holds exactly one f8).
inline constexpr std::array<WireColumn, 3> kWireFrameColumns = {
    {{"time", 8}, {"position", 12}, {"velocity", 12}}};

/// `bye` payload part 2: u64 events, u64 frames, u64 ledger_rows, f64 end_time, u8 complete.
inline constexpr std::size_t kWireByeTotalsSize = 33;

[[nodiscard]] constexpr std::string_view wire_type_name(WireType type) noexcept {
    switch (type) {
    case WireType::hello:
        return "hello";
    case WireType::events:
        return "events";
    case WireType::frame:
        return "frame";
    case WireType::ledger:
        return "ledger";
    case WireType::bye:
        return "bye";
    }
    return "?";
}

[[nodiscard]] constexpr std::optional<WireType> wire_type_from_code(std::uint16_t code) noexcept {
    if (code >= 1 && code <= 5) {
        return static_cast<WireType>(code);
    }
    return std::nullopt;
}

[[nodiscard]] constexpr std::optional<WireType>
wire_type_from_name(std::string_view name) noexcept {
    for (std::uint16_t code = 1; code <= 5; ++code) {
        if (wire_type_name(static_cast<WireType>(code)) == name) {
            return static_cast<WireType>(code);
        }
    }
    return std::nullopt;
}

} // namespace drumbeat::schema
