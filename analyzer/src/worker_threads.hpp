#pragma once
/// @file worker_threads.hpp
/// run_workers(n, work): calls work(t) for every t in [0, n), t = 0 on the calling thread and
/// each other t on a thread of its own, and returns when every call has returned. The analyzer's
/// passes divide their work by t themselves (interleaved blocks, grids or pieces), so that the
/// order of every sum is fixed by t and not by the scheduler. work must not throw.
#include <cstddef>
#include <thread>
#include <vector>

namespace drumbeat::analyzer {

template <class Work>
void run_workers(std::size_t n, const Work& work) {
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < n; ++t) {
        pool.emplace_back(work, t);
    }
    work(std::size_t{0});
    for (auto& th : pool) {
        th.join();
    }
}

} // namespace drumbeat::analyzer
