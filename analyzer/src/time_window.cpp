#include "drumbeat/analyzer/time_window.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace drumbeat::analyzer {

void TimeWindow::validate(const std::string& option) const {
    if (!std::isfinite(t0) || !std::isfinite(t1) || !(t1 > t0)) {
        throw ConfigError(option, fmt::format("window [{}, {}) s is empty or not finite; allowed: "
                                              "T0:T1 with T1 > T0",
                                              t0, t1));
    }
}

std::vector<TimeWindow> sliding_windows(double start, double end, double width, double step,
                                        std::size_t max_windows) {
    if (!(width > 0.0) || !(step > 0.0) || !std::isfinite(width) || !std::isfinite(step)) {
        const bool width_bad = !(width > 0.0) || !std::isfinite(width);
        throw ConfigError(width_bad ? "--width" : "--step",
                          fmt::format("sliding windows need width > 0 and step > 0 "
                                      "(got width {} s, step {} s)",
                                      width, step));
    }
    if (!std::isfinite(start) || !std::isfinite(end) || !(end > start)) {
        throw ConfigError("--window", fmt::format("sliding windows need a range with end > start "
                                                  "(got [{}, {}) s)",
                                                  start, end));
    }
    const double count = std::floor((end - start - width) / step + 1e-9 * width / step) + 1.0;
    if (!(count >= 1.0)) {
        throw ConfigError("--width", fmt::format("{} s is longer than the run's range [{}, {}) s: "
                                                 "no sliding window fits; allowed: a width up "
                                                 "to {} s",
                                                 width, start, end, end - start));
    }
    if (count > static_cast<double>(max_windows)) {
        throw ConfigError(
            "--step",
            fmt::format("{} s gives {:.3g} sliding windows of [{}, {}) s; "
                        "allowed: at most {} (a step of at least {:.3g} "
                        "s)",
                        step, count, start, end, max_windows,
                        (end - start - width) /
                            static_cast<double>(std::max<std::size_t>(max_windows, 2) - 1)));
    }
    std::vector<TimeWindow> out;
    for (std::size_t m = 0; static_cast<double>(m) < count; ++m) {
        const double t0 = start + static_cast<double>(m) * step;
        out.push_back({t0, t0 + width});
    }
    return out;
}

} // namespace drumbeat::analyzer
