#pragma once
/// @file thread_range.hpp
/// The fixed work split of the threaded step (force_account.hpp): thread t of n takes items
/// [count·t/n, count·(t+1)/n). It depends on (count, t, n) alone, so a run is reproducible for
/// a given thread count.
#include <cstddef>
#include <utility>

namespace drumbeat::sim {

[[nodiscard]] inline std::pair<std::size_t, std::size_t> thread_range(std::size_t count, int t,
                                                                      int n) {
    const auto nn = static_cast<std::size_t>(n);
    const auto tt = static_cast<std::size_t>(t);
    return {count * tt / nn, count * (tt + 1) / nn};
}

} // namespace drumbeat::sim
