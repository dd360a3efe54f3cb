#pragma once
/// @file domain_times.hpp
/// DomainTimes: where a decomposed step's time goes on one rank (seconds of steady_clock,
/// summed over the run), for the profile that `DRUMBEAT_MPI_TIMES=1` prints at the end of a run
/// on ranks (docs/MPI.md "Profile"). PhaseTimer adds the time of one scope to one phase; with a
/// null DomainTimes it reads no clock (a single-process run never times).
#include <array>
#include <chrono>
#include <cstddef>
#include <string_view>

namespace drumbeat::sim {

enum class DomainPhase : std::size_t {
    drift,         ///< first half kick and drift of the owned particles, the stale test
    gather,        ///< a rebuild's (and an output row's) gather of the whole state
    pair_records,  ///< the open pair records sent to the ranks that evaluate them next
    guard_sort,    ///< the guard's check of a rebuild and the spatial re-sort
    list_build,    ///< the neighbour list built
    carry,         ///< the histories carried to the new list, packed, missing ones closed
    slab_cut,      ///< the new slabs, masks and ghost lists
    wall_records,  ///< the wall records of the particles that change owner
    pair_loop,     ///< the pair force loop (thread 0's time)
    wall_loop,     ///< the threads' force sums and the wall loop (thread 0's time)
    ghost_forward, ///< ghosts' x, v, ω from their owners, with the stale test's reduction
    ghost_reverse, ///< the forces on ghosts back to their owners
    kick,          ///< the second half kick
    agree,         ///< the agreement on kinetic energy, the guard's test, failure and stop
    count
};

inline constexpr std::array<std::string_view, static_cast<std::size_t>(DomainPhase::count)>
    kDomainPhaseNames{"drift",     "gather",    "pair_records", "guard_sort", "list_build",
                      "carry",     "slab_cut",  "wall_records", "pair_loop",  "wall_loop",
                      "ghost_fwd", "ghost_rev", "kick",         "agree"};

struct DomainTimes {
    std::array<double, static_cast<std::size_t>(DomainPhase::count)> seconds{};
};

class PhaseTimer {
public:
    PhaseTimer(DomainTimes* times, DomainPhase phase) noexcept : m_times(times), m_phase(phase) {
        if (m_times != nullptr) {
            m_start = std::chrono::steady_clock::now();
        }
    }
    PhaseTimer(const PhaseTimer&) = delete;
    PhaseTimer& operator=(const PhaseTimer&) = delete;
    ~PhaseTimer() {
        if (m_times != nullptr) {
            const std::chrono::duration<double> d = std::chrono::steady_clock::now() - m_start;
            m_times->seconds[static_cast<std::size_t>(m_phase)] += d.count();
        }
    }

private:
    DomainTimes* m_times;
    DomainPhase m_phase;
    std::chrono::steady_clock::time_point m_start{};
};

} // namespace drumbeat::sim
