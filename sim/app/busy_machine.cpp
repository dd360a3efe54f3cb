#include "busy_machine.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <sched.h>
#include <strings.h>

namespace drumbeat::sim::app {

std::optional<std::string> busy_machine_warning(double load, int cpus, int threads,
                                                const char* policy) {
    if (threads <= 1 || cpus < 1 || !(load >= 0.0)) {
        return std::nullopt;
    }
    if (policy != nullptr && strcasecmp(policy, "passive") == 0) {
        return std::nullopt;
    }
    if (load + threads <= cpus + 0.5) {
        return std::nullopt;
    }
    return fmt::format("load average {:.1f} on {} CPU{}: the {} threads of this run will wait "
                       "for cores, spinning at each step's barriers; set "
                       "OMP_WAIT_POLICY=passive (or run on fewer threads) when several runs "
                       "share these cores",
                       load, cpus, cpus == 1 ? "" : "s", threads);
}

std::optional<std::string> busy_machine_warning(int threads) {
    double load = 0;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (getloadavg(&load, 1) != 1 || sched_getaffinity(0, sizeof(set), &set) != 0) {
        return std::nullopt;
    }
    return busy_machine_warning(load, CPU_COUNT(&set), threads, std::getenv("OMP_WAIT_POLICY"));
}

} // namespace drumbeat::sim::app
