#pragma once
/// @file time_window.hpp
/// Half-open time windows [t0, t1) in s: an event or frame at t belongs to the window when
/// t0 <= t < t1 (an event at exactly t1 is excluded, one at t0 included).
#include <cstddef>
#include <string>
#include <vector>

namespace drumbeat::analyzer {

struct TimeWindow {
    double t0 = 0.0; ///< s, included
    double t1 = 0.0; ///< s, excluded

    [[nodiscard]] bool contains(double t) const noexcept { return t >= t0 && t < t1; }
    [[nodiscard]] double duration() const noexcept { return t1 - t0; }
    /// Throws ConfigError naming `option` unless both ends are finite and t1 > t0.
    void validate(const std::string& option = "--window") const;
};

/// Sliding windows [start + m·step, start + m·step + width) for m = 0, 1, … while the window
/// ends at or before `end` (within 1e-9·width). Throws ConfigError for width <= 0, step <= 0,
/// end <= start, or more than `max_windows` windows.
std::vector<TimeWindow> sliding_windows(double start, double end, double width, double step,
                                        std::size_t max_windows = 1'000'000);

} // namespace drumbeat::analyzer
