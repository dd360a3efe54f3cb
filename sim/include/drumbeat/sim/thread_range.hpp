#pragma once
/// @file thread_range.hpp
/// The work split of the threaded step (force_account.hpp). By default thread t of n takes
/// items [count·t/n, count·(t+1)/n): it depends on (count, t, n) alone, so a run is
/// reproducible for a given thread count. With SimulationOptions::balance_by_time the threads'
/// shares follow their measured speeds instead (rebalanced_shares below).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

namespace drumbeat::sim {

[[nodiscard]] inline std::pair<std::size_t, std::size_t> thread_range(std::size_t count, int t,
                                                                      int n) {
    const auto nn = static_cast<std::size_t>(n);
    const auto tt = static_cast<std::size_t>(t);
    return {count * tt / nn, count * (tt + 1) / nn};
}

/// Shares of the work that would give every thread the same time. Thread t did share[t] of the
/// work in busy[t] seconds, so its speed is share[t] / busy[t]; the target shares are
/// proportional to the speeds. The result moves `damping` of the way from `share` to the
/// target (timings are noisy), raises any share below floor / n to it before normalising the
/// shares to Σ = 1 (a stalled thread keeps some work, so its speed is still measured). Returns
/// `share` unchanged when a time is not finite and positive.
///
///   s_t = share_t / busy_t,   target_t = s_t / Σ s,   new_t = share_t + damping (target_t −
///   share_t)
[[nodiscard]] inline std::vector<double> rebalanced_shares(std::span<const double> share,
                                                           std::span<const double> busy,
                                                           double damping = 0.5,
                                                           double floor = 0.25) {
    std::vector<double> out(share.begin(), share.end());
    const std::size_t n = share.size();
    if (n == 0 || busy.size() != n) {
        return out;
    }
    double speed_sum = 0;
    for (std::size_t t = 0; t < n; ++t) {
        if (!(busy[t] > 0.0) || !std::isfinite(busy[t])) {
            return out;
        }
        speed_sum += share[t] / busy[t];
    }
    const double least = floor / static_cast<double>(n);
    double sum = 0;
    for (std::size_t t = 0; t < n; ++t) {
        const double target = share[t] / busy[t] / speed_sum;
        out[t] = std::max(least, share[t] + damping * (target - share[t]));
        sum += out[t];
    }
    for (double& s : out) {
        s /= sum;
    }
    return out;
}

/// Boundaries of `count` items split by `share` (Σ share = 1): thread t takes
/// [bounds[t], bounds[t+1]), bounds[0] = 0, bounds[n] = count.
[[nodiscard]] inline std::vector<std::size_t> share_bounds(std::size_t count,
                                                           std::span<const double> share) {
    std::vector<std::size_t> bounds(share.size() + 1, count);
    bounds[0] = 0;
    double cumulative = 0;
    for (std::size_t t = 1; t < share.size(); ++t) {
        cumulative += share[t - 1];
        const auto at =
            static_cast<std::size_t>(std::llround(cumulative * static_cast<double>(count)));
        bounds[t] = std::clamp(at, bounds[t - 1], count);
    }
    return bounds;
}

} // namespace drumbeat::sim
