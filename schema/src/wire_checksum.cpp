#include "drumbeat/schema/wire_checksum.hpp"

#include "drumbeat/schema/error.hpp"
#include "wire_bytes.hpp"

#include <array>
#include <fmt/format.h>

namespace drumbeat::schema {

namespace {

using Tables = std::array<std::array<std::uint32_t, 256>, 8>;

/// Slicing-by-8 tables: t[0] is the classic byte table; t[k][b] advances t[k-1][b] by one
/// zero byte.
constexpr Tables make_tables() {
    Tables t{};
    for (std::uint32_t b = 0; b < 256; ++b) {
        std::uint32_t c = b;
        for (int bit = 0; bit < 8; ++bit) {
            c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
        }
        t[0][b] = c;
    }
    for (std::size_t k = 1; k < 8; ++k) {
        for (std::uint32_t b = 0; b < 256; ++b) {
            const std::uint32_t prev = t[k - 1][b];
            t[k][b] = (prev >> 8) ^ t[0][prev & 0xFFu];
        }
    }
    return t;
}

constexpr Tables kTables = make_tables();

} // namespace

void WireChecksum::update(std::span<const std::byte> bytes) noexcept {
    std::uint32_t crc = m_state;
    const std::byte* p = bytes.data();
    std::size_t n = bytes.size();
    while (n >= 8) {
        const std::uint32_t lo = wire_detail::load<std::uint32_t>(p) ^ crc;
        const std::uint32_t hi = wire_detail::load<std::uint32_t>(p + 4);
        crc = kTables[7][lo & 0xFFu] ^ kTables[6][(lo >> 8) & 0xFFu] ^
              kTables[5][(lo >> 16) & 0xFFu] ^ kTables[4][lo >> 24] ^ kTables[3][hi & 0xFFu] ^
              kTables[2][(hi >> 8) & 0xFFu] ^ kTables[1][(hi >> 16) & 0xFFu] ^ kTables[0][hi >> 24];
        p += 8;
        n -= 8;
    }
    while (n > 0) {
        crc = (crc >> 8) ^ kTables[0][(crc ^ static_cast<std::uint32_t>(*p)) & 0xFFu];
        ++p;
        --n;
    }
    m_state = crc;
}

std::uint32_t WireChecksum::of(std::span<const std::byte> bytes) noexcept {
    WireChecksum c;
    c.update(bytes);
    return c.value();
}

std::uint32_t WireChecksum::of_message(WirePartView header,
                                       std::span<const WirePartView> payload) noexcept {
    WireChecksum c;
    c.update(header.first(wire_offset::checksum));
    c.update(header.subspan(wire_offset::checksum + 4));
    for (const WirePartView part : payload) {
        std::array<std::byte, 8> length{};
        wire_detail::store<std::uint64_t>(length.data(), part.size());
        c.update(length);
        c.update(part);
    }
    return c.value();
}

void WireChecksum::seal(WireMessage& message) {
    if (message.size() < 2 || message[1].size() != kWireHeaderSize) {
        throw SchemaMismatch(
            fmt::format("cannot seal a message of {} parts whose part 1 is not a {}-byte header",
                        message.size(), kWireHeaderSize));
    }
    std::vector<WirePartView> views(message.begin() + 2, message.end());
    const std::uint32_t crc = of_message(message[1], views);
    wire_detail::store<std::uint32_t>(message[1].data() + wire_offset::checksum, crc);
}

} // namespace drumbeat::schema
