// MpiDomain's reductions (mpi_domain.hpp): the stability guard's test of the run and sums in
// rank order, so that no rank reads the state of the particles it does not hold current.
//
// check_stability: each rank applies StabilityGuard::test to the particles it owns (every
// particle has one owner, whose copy is current) and keeps the one of lowest id that fails,
// with its position. One MPI_Allgather of 5 doubles a rank {failure or −1, id, x, y, z} gives
// every rank every rank's candidate; each picks the lowest id (so the values come from the
// particle's owner) and throws StabilityGuard::fail_particle's message: the same text, kind,
// step and id on every rank, and the same as one process gives when that particle is the only
// one failing (one process names the first failing by index, so with several failing
// particles the two may name different ones). With none failing and the run's kinetic energy
// above the bound, a second MPI_Allgather of 3 doubles a rank {|v|², id, |v|} of each rank's
// fastest particle names the fastest of the run (the largest |v|², then the lowest id).
// Before the first rebuild (no owners yet) every rank tests every particle: they all hold the
// same state then, and find the same.
//
// sum: MPI_Allgather of the values, added in rank order on every rank (as agree()).
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "mpi_gather.hpp"
#include "vec3_pack.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace drumbeat::sim {

namespace {
constexpr std::size_t kFinding = 5; // failure (−1: none), id, x, y, z
constexpr std::size_t kFastest = 3; // |v|², id, |v|
} // namespace

void MpiDomain::check_stability(const DomainView& view, double kinetic) {
    const PhaseTimer timer(times(), DomainPhase::agree);
    if (view.guard == nullptr) {
        throw InternalError("the stability guard's test of the ranks has no guard");
    }
    const StabilityGuard& guard = *view.guard;
    const ParticleState& p = view.particles;
    const bool divided = !m_particle_mask.empty();
    const std::size_t count = divided ? m_owned.size() : p.size();
    auto index = [&](std::size_t k) -> std::size_t { return divided ? m_owned[k] : k; };
    double mine[kFinding] = {-1.0, 0.0, 0.0, 0.0, 0.0};
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = index(k);
        const auto failure = guard.test(p, i);
        if (failure && (mine[0] < 0.0 || p.id[i] < mine[1])) {
            mine[0] = static_cast<double>(*failure);
            mine[1] = static_cast<double>(p.id[i]);
            put_vec3(mine + 2, p.x[i]);
        }
    }
    const auto ranks = static_cast<std::size_t>(m_size);
    std::vector<double> all = all_gather_values(m_comm, mine, kFinding, m_stats.bytes_sent);
    const double* first = nullptr;
    for (std::size_t r = 0; r < ranks; ++r) {
        const double* f = all.data() + kFinding * r;
        if (f[0] >= 0.0 && (first == nullptr || f[1] < first[1])) {
            first = f;
        }
    }
    if (first != nullptr) {
        const auto id = static_cast<std::uint32_t>(first[1]);
        Vec3 x = get_vec3(first + 2);
        if (m_local_guard_values) { // a test's broken agreement: this rank's copy
            index_by_id(p);
            x = m_index[id] != kNotHeld ? p.x[m_index[id]] : Vec3::Constant(NAN); // (none held)
        }
        guard.fail_particle(static_cast<StabilityFailure>(static_cast<int>(first[0])), id, x,
                            view.clock);
    }
    if (!(kinetic > guard.energy_limit())) {
        return;
    }
    double fastest[kFastest] = {-1.0, 0.0, 0.0}; // −1: this rank owns none
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = index(k);
        const double v2 = p.v[i].squaredNorm();
        if (v2 > fastest[0] || (v2 == fastest[0] && p.id[i] < fastest[1])) {
            fastest[0] = v2;
            fastest[1] = static_cast<double>(p.id[i]);
            fastest[2] = p.v[i].norm();
        }
    }
    all = all_gather_values(m_comm, fastest, kFastest, m_stats.bytes_sent);
    const double* top = nullptr;
    for (std::size_t r = 0; r < ranks; ++r) {
        const double* f = all.data() + kFastest * r;
        if (f[0] >= 0.0 && (top == nullptr || f[0] > top[0] || (f[0] == top[0] && f[1] < top[1]))) {
            top = f;
        }
    }
    if (top == nullptr) {
        guard.fail_runaway(kinetic, -1, 0.0, view.clock);
    }
    const auto id = static_cast<std::int64_t>(top[1]);
    double speed = top[2];
    if (m_local_guard_values) {
        index_by_id(p);
        const std::uint32_t i = m_index[static_cast<std::size_t>(id)];
        speed = i != kNotHeld ? p.v[i].norm() : NAN;
    }
    guard.fail_runaway(kinetic, id, speed, view.clock);
}

void MpiDomain::sum(std::span<double> values) {
    const auto ranks = static_cast<std::size_t>(m_size);
    const std::size_t k = values.size();
    const std::vector<double> all = all_gather_values(m_comm, values.data(), k, m_stats.bytes_sent);
    for (std::size_t c = 0; c < k; ++c) {
        values[c] = 0.0;
        for (std::size_t r = 0; r < ranks; ++r) {
            values[c] += all[r * k + c];
        }
    }
}

} // namespace drumbeat::sim
