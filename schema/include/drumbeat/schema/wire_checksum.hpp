#pragma once
/// @file wire_checksum.hpp
/// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial value and final xor 0xFFFFFFFF;
/// check value of "123456789" = 0xCBF43926), computed slicing-by-8.
///
/// The checksum of a message (header field at offset 28) covers:
///   the 64 header bytes except the checksum field itself (bytes 0..27 and 32..63), then for each
///   payload part 2.. in order: its length as u64 little endian, then its bytes.
/// Part 0 (the type name) is not covered; the decoder checks it against the header's type code.
#include "drumbeat/schema/wire_format.hpp"

#include <cstdint>
#include <span>

namespace drumbeat::schema {

class WireChecksum {
public:
    void update(std::span<const std::byte> bytes) noexcept;
    [[nodiscard]] std::uint32_t value() const noexcept { return ~m_state; }

    /// One-shot CRC-32 of a byte string.
    [[nodiscard]] static std::uint32_t of(std::span<const std::byte> bytes) noexcept;

    /// Checksum of a message as defined above. `header` must hold kWireHeaderSize bytes.
    [[nodiscard]] static std::uint32_t of_message(WirePartView header,
                                                  std::span<const WirePartView> payload) noexcept;

    /// Recomputes the checksum of a message (parts 0, 1, payload) and writes it into its header.
    /// For encoders and for tools that edit a message; throws SchemaMismatch if part 1 is not a
    /// header-sized part.
    static void seal(WireMessage& message);

private:
    std::uint32_t m_state = 0xFFFFFFFFu;
};

} // namespace drumbeat::schema
