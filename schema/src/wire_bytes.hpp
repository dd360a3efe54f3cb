#pragma once
/// @file wire_bytes.hpp
/// Private helpers of the wire codec: little-endian stores and loads through memcpy (the host is
/// little endian, asserted in wire_format.hpp), overflow-safe size products, printable excerpts.
#include "drumbeat/schema/ledger_record.hpp"
#include "drumbeat/schema/wire_format.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>

namespace drumbeat::schema::wire_detail {

template <class T>
void store(std::byte* dst, T value) noexcept {
    static_assert(std::is_trivially_copyable_v<T>);
    std::memcpy(dst, &value, sizeof(T));
}

template <class T>
[[nodiscard]] T load(const std::byte* src) noexcept {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, src, sizeof(T));
    return value;
}

/// The ledger's members in kLedgerColumns order: wire column c of a ledger message is member c.
inline constexpr std::array<double LedgerRecord::*, 10> kLedgerMembers = {
    &LedgerRecord::time,
    &LedgerRecord::kinetic,
    &LedgerRecord::rotational,
    &LedgerRecord::gravitational,
    &LedgerRecord::elastic,
    &LedgerRecord::drive_work,
    &LedgerRecord::dissipated_normal,
    &LedgerRecord::dissipated_tangential,
    &LedgerRecord::dissipated_rolling,
    &LedgerRecord::drum_torque};
static_assert(kLedgerMembers.size() == kLedgerColumns.size());

/// a·b, or nullopt if it does not fit in size_t.
[[nodiscard]] inline std::optional<std::size_t> checked_mul(std::uint64_t a,
                                                            std::uint64_t b) noexcept {
    constexpr auto max = std::numeric_limits<std::size_t>::max();
    if (a != 0 && b > max / a) {
        return std::nullopt;
    }
    return static_cast<std::size_t>(a * b);
}

/// Up to 32 bytes of a part as text, non-printable bytes as \xNN, for error messages.
[[nodiscard]] inline std::string printable(WirePartView bytes) {
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    const std::size_t n = bytes.size() < 32 ? bytes.size() : 32;
    for (std::size_t k = 0; k < n; ++k) {
        const auto c = static_cast<unsigned char>(bytes[k]);
        if (c >= 0x20 && c < 0x7F && c != '\\') {
            out.push_back(static_cast<char>(c));
        } else {
            out += "\\x";
            out.push_back(kHex[c >> 4]);
            out.push_back(kHex[c & 0xF]);
        }
    }
    if (bytes.size() > n) {
        out += "...";
    }
    return out;
}

} // namespace drumbeat::schema::wire_detail
