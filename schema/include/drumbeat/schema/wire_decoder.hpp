#pragma once
/// @file wire_decoder.hpp
/// Decodes and validates one stream message (docs/STREAM_PROTOCOL.md). Stateless: sequence gaps
/// and the hello/bye bracket are the receiver's business (WireSequenceTracker helps).
///
/// Every defect is a SchemaMismatch whose message names it; the decoder never reads outside a
/// part, and allocates only after checking that the parts hold exactly what the header's count
/// says, so an allocation never exceeds the bytes received. Checks, in order:
///   2..16 parts; header: >= 8 bytes, magic "DRMB", schema version, exactly 64 bytes, known type
///   code; part 0 a known type name that agrees with the code; no flag but has_ids (events only);
///   the part count of the type; the CRC-32; then the count against its limit, every column's
///   size against count × width (overflow-checked), and the contents: finite, non-decreasing
///   times; known kinds; the header time range equal to the records'; hello JSON well formed and
///   a valid RunMeta of the same run id; bye `complete` 0 or 1.
#include "drumbeat/schema/wire_format.hpp"
#include "drumbeat/schema/wire_message.hpp"

#include <cstdint>
#include <span>

namespace drumbeat::schema {

/// Per-message limits (a message over a limit is refused before anything is allocated).
struct WireLimits {
    std::uint64_t max_events = std::uint64_t{1} << 24;       ///< events per `events` message
    std::uint64_t max_particles = std::uint64_t{1} << 24;    ///< particles per `frame`
    std::uint64_t max_ledger_rows = std::uint64_t{1} << 20;  ///< rows per `ledger`
    std::uint64_t max_hello_bytes = std::uint64_t{1} << 28;  ///< JSON bytes of `hello` (256 MiB)
    std::uint64_t max_reason_bytes = std::uint64_t{1} << 16; ///< reason text of `bye`
};

class WireDecoder {
public:
    explicit WireDecoder(WireLimits limits = {}) noexcept : m_limits(limits) {}

    /// Parts seen in place (e.g. the frames of a received zmq multipart message).
    [[nodiscard]] DecodedMessage decode(std::span<const WirePartView> parts) const;
    [[nodiscard]] DecodedMessage decode(const WireMessage& parts) const;

    [[nodiscard]] const WireLimits& limits() const noexcept { return m_limits; }

private:
    WireLimits m_limits;
};

} // namespace drumbeat::schema
