// MpiDomain's work by particle: the weights of a work-balanced cut (slab_cut.hpp, WorkWeight),
// gathered at a rebuild, and the per-rank work counts of the summary (MpiDomainStats).
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/slab_cut.hpp"
#include "mpi_gather.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fmt/format.h>

namespace drumbeat::sim {

// Before the re-sort, after gather_z (so the particles' indices are the last rebuild's and
// m_index maps ids to them): each rank weighs the particles it owns from the pairs it evaluated
// in the last list (a pair counts for its particle of smaller id, which this rank owns) and
// their open wall contacts, in id order.
std::vector<double> MpiDomain::own_work_weights(const DomainView& view) const {
    const ParticleState& p = view.particles;
    const std::size_t n = m_owner.size();
    const auto pairs = view.neighbours.pairs();
    const auto& slot = view.contacts.slot;
    std::vector<std::uint32_t> candidates(p.size(), 0), touching(p.size(), 0);
    for (const std::uint32_t k : m_pairs) {
        const auto [i, j] = pairs[k];
        const std::uint32_t e = p.id[i] < p.id[j] ? i : j;
        ++candidates[e];
        touching[e] += slot[k] >= 0 ? 1U : 0U;
    }
    std::vector<double> mine;
    mine.reserve(m_owned.size());
    for (std::size_t id = 0; id < n; ++id) {
        if (m_owner[id] == m_rank) {
            const std::uint32_t i = m_index[id];
            mine.push_back(WorkWeight::of(candidates[i], touching[i],
                                          std::popcount(view.contacts.walls.active[i])));
        }
    }
    return mine;
}

// The test slab_imbalance makes over every particle's weight, from the ranks' sums: each rank
// adds its particles' weights into the slab of their new z (the last faces), the sums are
// added in rank order (DomainHooks::sum: the same bits, so the same answer, on every rank).
// `failing` (this rank's count of particles the guard stops at) travels in the same sum and
// comes back as the run's.
bool MpiDomain::faces_hold(std::span<const double> own_weights, double& failing) {
    const auto ranks = static_cast<std::size_t>(m_size);
    std::vector<double> sums(ranks + 2, 0.0); // by slab, then the total and the failing
    std::size_t m = 0;
    for (std::size_t id = 0; id < m_owner.size(); ++id) {
        if (m_owner[id] == m_rank) {
            const double w = own_weights[m++];
            if (std::isfinite(m_z[id])) {
                sums[slab_of(m_bounds, m_z[id])] += w;
            }
            sums[ranks] += w;
        }
    }
    sums[ranks + 1] = failing;
    sum(sums);
    failing = sums[ranks + 1];
    const double total = sums[ranks];
    const double largest =
        *std::max_element(sums.begin(), sums.begin() + static_cast<std::ptrdiff_t>(ranks));
    const double imbalance = total > 0.0 ? largest * static_cast<double>(ranks) / total : 1.0;
    return imbalance <= 1.0 + m_tolerance;
}

// Every rank receives every rank's weights in id order (as gather_z's z), which it places by the
// owners every rank holds alike (by id).
void MpiDomain::gather_work_weights(const std::vector<double>& own_weights) {
    const std::size_t n = m_owner.size();
    std::vector<int> counts;
    const std::vector<double> all = all_gather(m_comm, own_weights, counts, m_stats.bytes_sent);
    std::vector<std::size_t> at(counts.size(), 0);
    for (std::size_t r = 1; r < counts.size(); ++r) {
        at[r] = at[r - 1] + static_cast<std::size_t>(counts[r - 1]);
    }
    std::vector<std::size_t> end(at);
    for (std::size_t r = 0; r < counts.size(); ++r) {
        end[r] += static_cast<std::size_t>(counts[r]);
    }
    m_weight.assign(n, 0.0);
    for (std::size_t id = 0; id < n; ++id) {
        const auto r = static_cast<std::size_t>(m_owner[id]);
        if (at[r] >= end[r]) {
            throw InternalError(fmt::format("work weights: rank {} sent {} weights, fewer than "
                                            "the particles it owns",
                                            r, counts[r]));
        }
        m_weight[id] = all[at[r]++];
    }
    m_weighted = true;
}

// After the rebuild: what this rank evaluates until the next one, added to the stats once per
// force sample (exchange_forces).
void MpiDomain::count_work(const DomainView& view) {
    const auto& slot = view.contacts.slot;
    m_work = {};
    m_work.particles = m_owned.size();
    m_work.candidates = m_pairs.size();
    for (const std::uint32_t k : m_pairs) {
        m_work.touching += slot[k] >= 0 ? 1 : 0;
    }
    for (const std::uint32_t i : m_owned) {
        m_work.walls += static_cast<std::uint64_t>(std::popcount(view.contacts.walls.active[i]));
    }
}

} // namespace drumbeat::sim
