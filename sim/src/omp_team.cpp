#include "drumbeat/sim/omp_team.hpp"

#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <stdexcept>

namespace drumbeat::sim {

void check_thread_limit(int threads) {
    const int limit = omp_get_thread_limit();
    if (threads > limit) {
        throw ConfigError("threads", fmt::format("{} threads asked, but OpenMP allows at most {} "
                                                 "(OMP_THREAD_LIMIT): ask for at most {} threads",
                                                 threads, limit, limit));
    }
}

void claim_full_teams(int threads) {
    if (threads <= 1) {
        return;
    }
    omp_set_dynamic(0);
    if (omp_get_active_level() >= omp_get_max_active_levels()) {
        throw std::logic_error(
            fmt::format("the step of {} threads was called inside a parallel region that may "
                        "not nest (OMP_MAX_ACTIVE_LEVELS {}): it would run on one thread",
                        threads, omp_get_max_active_levels()));
    }
}

} // namespace drumbeat::sim
