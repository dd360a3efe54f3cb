#pragma once
/// @file busy_machine.hpp
/// A warning for a run of several threads on a machine whose cores are already busy. OpenMP's
/// default wait policy (libgomp: spin for a while, then sleep) lets a thread that reached a
/// barrier hold its core spinning while the thread it waits for has no core: the step of a
/// two-thread run of the tiny drum took 15–35 s instead of 1 s beside a second such run on
/// two busy cores, and about 1 s with OMP_WAIT_POLICY=passive (docs/PERFORMANCE.md, "Several
/// runs on the same cores"). The policy is read once when the OpenMP runtime loads, so the
/// program can only say so.
#include <optional>
#include <string>

namespace drumbeat::sim::app {

/// The warning (without the program's prefix) when `threads` > 1 threads would share `cpus`
/// usable CPUs with a 1-minute load average `load`: load + threads > cpus + 0.5, and the wait
/// policy `policy` (OMP_WAIT_POLICY, null when unset) is not passive; nothing otherwise.
[[nodiscard]] std::optional<std::string> busy_machine_warning(double load, int cpus, int threads,
                                                              const char* policy);

/// The same for this process: the 1-minute load average (getloadavg), the CPUs it may run on
/// (sched_getaffinity) and OMP_WAIT_POLICY; nothing when either cannot be read.
[[nodiscard]] std::optional<std::string> busy_machine_warning(int threads);

} // namespace drumbeat::sim::app
