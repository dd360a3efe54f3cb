#include "drumbeat/sim/partition.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/omp_team.hpp"
#include "drumbeat/sim/thread_range.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace drumbeat::sim {

void Partition::set_threads(int threads) {
    if (threads < 1) {
        throw ConfigError("threads", fmt::format("thread count {} is not at least 1", threads));
    }
    check_thread_limit(threads);
    m_threads = threads;
    m_shares.assign(static_cast<std::size_t>(threads), 1.0 / threads);
    m_equal_shares = true;
    m_reach.resize(static_cast<std::size_t>(threads));
}

void Partition::set_shares(std::span<const double> shares) {
    if (shares.size() != static_cast<std::size_t>(m_threads)) {
        throw ConfigError("threads",
                          fmt::format("{} thread shares for {} threads", shares.size(), m_threads));
    }
    double sum = 0;
    for (const double share : shares) {
        if (!(share > 0.0) || !std::isfinite(share)) {
            throw ConfigError("threads", fmt::format("thread share {} is not positive", share));
        }
        sum += share;
    }
    for (std::size_t t = 0; t < shares.size(); ++t) {
        m_shares[t] = shares[t] / sum;
    }
    m_equal_shares = false;
}

void Partition::rebalance(std::span<const double> busy) {
    m_shares = rebalanced_shares(m_shares, busy);
    m_equal_shares = false;
}

std::pair<std::size_t, std::size_t> Partition::particles(int t, std::size_t n) const noexcept {
    if (m_particles.size() != static_cast<std::size_t>(m_threads) + 1 || m_particles.back() != n) {
        return thread_range(n, t, m_threads);
    }
    return {m_particles[static_cast<std::size_t>(t)], m_particles[static_cast<std::size_t>(t) + 1]};
}

void Partition::split(std::span<const std::int32_t> in_contact, std::size_t n) {
    const std::size_t n_pairs = in_contact.size();
    const auto threads = static_cast<std::size_t>(m_threads);
    m_pairs.assign(threads + 1, n_pairs);
    m_pairs[0] = 0;
    m_reach.resize(threads);
    if (m_equal_shares || m_shares.size() != threads) {
        m_particles.resize(threads + 1);
        for (std::size_t t = 0; t < threads; ++t) {
            m_particles[t] = thread_range(n, static_cast<int>(t), m_threads).first;
        }
        m_particles[threads] = n;
    } else {
        m_particles = share_bounds(n, m_shares);
    }
    if (threads == 1) {
        return;
    }
    std::size_t total = 0;
    for (const std::int32_t slot : in_contact) {
        total += 1 + (slot >= 0 ? kTouchingWeight : 0);
    }
    std::vector<double> reach(threads, 1.0); // cumulative share at the end of each range
    if (!m_equal_shares && m_shares.size() == threads) {
        double cumulative = 0;
        for (std::size_t t = 0; t < threads; ++t) {
            cumulative += m_shares[t];
            reach[t] = cumulative;
        }
    }
    std::size_t sum = 0;
    std::size_t t = 1;
    for (std::size_t k = 0; k < n_pairs && t < threads; ++k) {
        sum += 1 + (in_contact[k] >= 0 ? kTouchingWeight : 0);
        const auto reached = [&] {
            return m_equal_shares
                       ? sum * threads >= total * t
                       : static_cast<double>(sum) >= reach[t - 1] * static_cast<double>(total);
        };
        while (t < threads && reached()) {
            m_pairs[t++] = k + 1;
        }
    }
}

void Partition::find_reach(std::size_t t, std::span<const PairIJ> pairs, std::size_t n) {
    std::size_t low = n;
    std::size_t high = 0;
    for (std::size_t k = m_pairs[t]; k < m_pairs[t + 1]; ++k) {
        low = std::min<std::size_t>(low, pairs[k].i); // i < j
        high = std::max<std::size_t>(high, pairs[k].j + std::size_t{1});
    }
    m_reach[t] = {std::min(low, high), high};
}

} // namespace drumbeat::sim
