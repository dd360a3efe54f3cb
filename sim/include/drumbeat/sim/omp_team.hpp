#pragma once
/// @file omp_team.hpp
/// OpenMP teams of exactly the size the step was split for. The step hands out its work by
/// thread number in a fixed number of shares (partition.hpp): a team with fewer threads than
/// asked would leave shares undone, a wrong answer without an error. OpenMP starts fewer
/// threads than a `num_threads` clause asks when dynamic adjustment is on (OMP_DYNAMIC=true,
/// by the load average), above the thread limit (OMP_THREAD_LIMIT), and inside another active
/// parallel region once no further level may be active (OMP_MAX_ACTIVE_LEVELS, nesting off).
/// Dynamic adjustment is switched off for the calling thread; the other two are refused.

namespace drumbeat::sim {

/// ConfigError("threads") when `threads` exceeds the OpenMP thread limit (OMP_THREAD_LIMIT).
void check_thread_limit(int threads);

/// Before the parallel regions of a step on the calling thread: dynamic adjustment off, and
/// std::logic_error when a region of `threads` > 1 would start inside an active region that
/// may not nest (it would get one thread).
void claim_full_teams(int threads);

} // namespace drumbeat::sim
