#pragma once
/// A synthetic, seeded run for the sink tests and the crash-test programs: event i, frame k and
/// ledger row k are pure functions of (seed, index), so a checker regenerates any of them
/// independently of the code that wrote them. Header-only (shared by tests/recorder and
/// tests/scripts).
///
///   event i: time = floor(i / 2) · 1 µs (pairs of equal times on purpose), position in
///            [−0.1, 0.1]² × [0, 0.05] m, energies in [0, 1e-6) J, pair < 5, kind 10 % segment
///   ids i:   (i mod N, i mod 3 == 0 ? wall : (i + 1) mod N)
///   frame k: time `t`, position/velocity values drawn from (seed, k, j)
#include "../support/run_meta_builder.hpp"
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/ledger_record.hpp"
#include "drumbeat/schema/run_meta.hpp"

#include <cstdint>
#include <cstring>
#include <string>

namespace drumbeat::test {

/// splitmix64: a well-mixed 64-bit value from a counter.
inline std::uint64_t mix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/// A float in [0, 1) from (seed, a, b).
inline float unit_float(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
    const std::uint64_t h = mix64(seed ^ mix64(a * 0x100000001B3ull + b));
    return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

inline constexpr double kSyntheticEventDt = 1e-6; ///< s between distinct event times

inline schema::CollisionEvent synthetic_event(std::uint64_t seed, std::uint64_t i) {
    schema::CollisionEvent e{};
    e.time = static_cast<double>(i / 2) * kSyntheticEventDt;
    e.position[0] = 0.2f * unit_float(seed, i, 0) - 0.1f;
    e.position[1] = 0.2f * unit_float(seed, i, 1) - 0.1f;
    e.position[2] = 0.05f * unit_float(seed, i, 2);
    e.energy_normal = 1e-6f * unit_float(seed, i, 3);
    e.energy_tangential = 1e-7f * unit_float(seed, i, 4);
    e.energy_rolling = 1e-8f * unit_float(seed, i, 5);
    e.impact_speed = unit_float(seed, i, 6);
    e.pair = static_cast<std::uint8_t>(unit_float(seed, i, 7) * 4.99f);
    e.kind = unit_float(seed, i, 8) < 0.1f ? schema::EventKind::segment : schema::EventKind::closed;
    return e;
}

inline schema::EventIds synthetic_ids(std::uint64_t i, std::uint32_t particles) {
    const auto n = static_cast<std::uint64_t>(particles);
    return {static_cast<std::uint32_t>(i % n),
            i % 3 == 0 ? schema::kWallId : static_cast<std::uint32_t>((i + 1) % n)};
}

/// Events [first, first + count) of the run, with ids when `ids`.
inline schema::EventBatch synthetic_batch(std::uint64_t seed, std::uint64_t first,
                                          std::size_t count, bool ids, std::uint32_t particles) {
    schema::EventBatch b;
    b.events.reserve(count);
    for (std::uint64_t i = first; i < first + count; ++i) {
        b.events.push_back(synthetic_event(seed, i));
        if (ids) {
            b.ids.push_back(synthetic_ids(i, particles));
        }
    }
    return b;
}

inline schema::Frame synthetic_frame(std::uint64_t seed, std::uint64_t k, double time,
                                     std::size_t particles) {
    schema::Frame f;
    f.time = time;
    f.position.resize(3 * particles);
    f.velocity.resize(3 * particles);
    for (std::size_t j = 0; j < 3 * particles; ++j) {
        f.position[j] = 0.1f * unit_float(seed, 1000003 + k, 2 * j) - 0.05f;
        f.velocity[j] = 2.0f * unit_float(seed, 1000003 + k, 2 * j + 1) - 1.0f;
    }
    return f;
}

inline schema::LedgerRecord synthetic_ledger(std::uint64_t seed, std::uint64_t k, double time) {
    schema::LedgerRecord r{};
    r.time = time;
    double* v = &r.kinetic;
    for (int c = 0; c < 9; ++c) {
        v[c] = static_cast<double>(unit_float(seed, 7000003 + k, static_cast<std::uint64_t>(c)));
    }
    return r;
}

/// The meta of a synthetic run: the standard synthetic meta (run_meta_builder.hpp) with this
/// seed and `particles` particles (first quarter media).
inline schema::RunMeta synthetic_meta(std::uint64_t seed, std::size_t particles) {
    return RunMetaBuilder()
        .run_id("f11e5eed" + std::to_string(seed))
        .seed(seed)
        .particles(particles)
        .build();
}

/// Bitwise equality of two trivially copyable values (memcmp: NaN payloads and −0 included).
template <class T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

} // namespace drumbeat::test
