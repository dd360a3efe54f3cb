#pragma once
/// @file partition.hpp
/// Partition: who owns which particles and which pairs of the pair list. Today the owners are
/// the OpenMP threads of one process (force_account.hpp); the same split is the unit a
/// decomposition over processes would hand out.
///
/// Thread t owns the contiguous pair range [pair_begin(t), pair_end(t)) and the particle range
/// particles(t) (kicks, force sums, walls). Pair ranges carry equal expected work: a touching
/// pair costs about fifteen rejected candidates (per-thread timings with sim_bench), so pair k
/// weighs 1 + 14·[k is in contact]. With unequal shares (set_shares, rebalance) thread t's
/// range ends where the cumulative weight reaches Σ_{u≤t} share_u of the total, and its
/// particles are the same fraction of the particle list. The split depends on the state and the
/// shares alone, so with fixed shares a run is reproducible for a thread count.
#include "drumbeat/sim/pair_ij.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace drumbeat::sim {

class SimulationCheckpoint;

class Partition {
public:
    friend class SimulationCheckpoint; ///< saves and restores the state (simulation_checkpoint.hpp)
    static constexpr std::size_t kTouchingWeight = 14;

    /// ≥ 1 threads (ConfigError otherwise), equal shares, nothing split yet.
    void set_threads(int threads);
    /// One positive, finite share per thread (ConfigError otherwise), normalised to Σ = 1.
    void set_shares(std::span<const double> shares);
    /// New shares from the threads' busy times (thread_range.hpp rebalanced_shares).
    void rebalance(std::span<const double> busy);

    [[nodiscard]] int threads() const noexcept { return m_threads; }
    [[nodiscard]] std::span<const double> shares() const noexcept { return m_shares; }
    [[nodiscard]] bool equal_shares() const noexcept { return m_equal_shares; }

    /// Splits a pair list of in_contact.size() pairs (in_contact[k] ≥ 0: pair k is in contact)
    /// and n particles among the threads.
    void split(std::span<const std::int32_t> in_contact, std::size_t n);
    [[nodiscard]] std::size_t pair_begin(std::size_t t) const noexcept { return m_pairs[t]; }
    [[nodiscard]] std::size_t pair_end(std::size_t t) const noexcept { return m_pairs[t + 1]; }
    /// The pair bounds as a whole (size threads + 1).
    [[nodiscard]] std::span<const std::size_t> pair_bounds() const noexcept { return m_pairs; }
    /// Thread t's particles of n: the split's, or thread_range() when n changed since.
    [[nodiscard]] std::pair<std::size_t, std::size_t> particles(int t,
                                                                std::size_t n) const noexcept;

    /// The particles thread t's pairs reach: [first, second) holds every i and j of its range
    /// (i < j), so its force buffer is zero outside. Recomputed from the list (after a split or
    /// a relabelling of the pairs).
    void find_reach(std::size_t t, std::span<const PairIJ> pairs, std::size_t n);
    [[nodiscard]] std::pair<std::size_t, std::size_t> reach(std::size_t t) const noexcept {
        return m_reach[t];
    }

private:
    int m_threads = 1;
    std::vector<double> m_shares{1.0}; ///< of the work per thread, Σ = 1
    bool m_equal_shares = true;        ///< the fixed split (integer boundaries)
    std::vector<std::size_t> m_pairs{0, 0};
    std::vector<std::size_t> m_particles;
    std::vector<std::pair<std::size_t, std::size_t>> m_reach{{0, 0}};
};

} // namespace drumbeat::sim
