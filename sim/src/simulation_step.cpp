// The order of one step of Simulation, and the parallel region of the forces. The parts it
// drives: Integrator (kicks, drift), NeighbourList (pair candidates), spatial_order (the
// Morton re-sort), Partition (who owns which pairs and particles), ContactStore (histories),
// the force loop (force_loop_pairs.cpp, force_loop_walls.cpp), EnergyLedger and
// StabilityGuard.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/integrator.hpp"
#include "drumbeat/sim/omp_team.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/spatial_order.hpp"
#include "drumbeat/sim/vector_capacity.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <omp.h>
#include <optional>

namespace drumbeat::sim {

namespace {
/// The decomposition's profile (domain_times.hpp), or null: a single process never times.
DomainTimes* times_of(DomainHooks* domain) noexcept {
    return domain != nullptr ? domain->times() : nullptr;
}

/// The entries of `all` (ascending indices) in [begin, end).
std::span<const std::uint32_t> indices_in(std::span<const std::uint32_t> all, std::size_t begin,
                                          std::size_t end) noexcept {
    const auto* first = std::lower_bound(all.data(), all.data() + all.size(), begin);
    const auto* last = std::lower_bound(first, all.data() + all.size(), end);
    return {first, last};
}
} // namespace

// One step, in order (velocity Verlet, integrator.hpp):
//   1. first half kick and drift of each thread's particles; their forces restart from
//      gravity; the displacement since the neighbour build is checked in the same pass
//   2. the clock advances (t, and the drum speed of t during spin-up)
//   3-7. sample_forces(): when the list is stale, the guard checks the drifted positions and,
//      every sort_every_rebuilds builds, the particles are re-sorted (every per-particle array
//      is reallocated: nothing may hold a pointer into them across this); the threads' sums
//      are cleared; the list is rebuilt, histories carried, pairs and particles split; then
//      the force region, which ends with each thread's second half kick; then the threads'
//      sums, in thread order, into the ledger and the event collector
//   8. the stability guard, on the kinetic energy of the second half kick
// With a domain (domain_hooks.hpp) steps 1 and 7 cover this rank's own particles; after 2 the
// stale test is combined over the ranks and the ghosts updated (after_drift), the state is
// gathered before a rebuild (before_rebuild), the forces on ghosts go to their owners before the
// second half kick (exchange_forces), and the kinetic energy and the guard's test are the run's
// (agree).
void Simulation::step() {
    prepare_forces();
    const std::size_t n = m_p.size();
    const int threads = m_partition.threads();
    const bool built = m_neighbours.built_for(n);
    const Vec3* x_build = built ? m_neighbours.build_positions().data() : m_p.x.data();
    const double limit2 = m_neighbours.displacement_limit2();
    bool stale = !built; // before a first build the list is stale anyway
    const bool timed = m_options.balance_by_time && threads > 1;
    const bool owned = m_domain != nullptr && m_domain->particle_mask() != nullptr;
    // With a domain the last agree said whether this drift makes the list stale on any rank
    // (Integrator::NextDrift): the drift need not test, and no reduction waits for it.
    const bool agreed = owned && m_next_stale_agreed;
    m_next_stale_agreed = false;
    stale = stale || (agreed && m_next_stale);
    std::optional<PhaseTimer> drift_timer(std::in_place, times_of(m_domain), DomainPhase::drift);
#pragma omp parallel num_threads(threads) if (threads > 1) reduction(|| : stale)
    {
        const int thread = threads > 1 ? omp_get_thread_num() : 0;
        const auto [begin, end] = m_partition.particles(thread, n);
        const double start = timed ? omp_get_wtime() : 0.0;
        if (!owned) {
            stale =
                stale | Integrator::kick_drift(m_p, begin, end, m_dt, m_gravity, x_build, limit2);
        } else { // the particles other ranks hold as ghosts first: they travel while the rest drift
            const Vec3* test = agreed ? nullptr : x_build;
            stale = stale | Integrator::kick_drift_owned(
                                m_p, indices_in(m_domain->boundary_particles(), begin, end), m_dt,
                                m_gravity, test, limit2);
            if (threads > 1) {
#pragma omp barrier
            }
#pragma omp master
            m_domain->post_ghosts(domain_view());
            stale = stale | Integrator::kick_drift_owned(
                                m_p, indices_in(m_domain->inner_particles(), begin, end), m_dt,
                                m_gravity, test, limit2);
        }
        if (timed) {
            m_accounts[static_cast<std::size_t>(thread)].busy += omp_get_wtime() - start;
        }
    }
    drift_timer.reset();
    ++m_steps;
    ++m_steps_since_origin;
    m_time = m_time_origin + static_cast<double>(m_steps_since_origin) * m_dt;
    m_omega = spun_up_omega();
    if (m_domain != nullptr) {
        stale = m_domain->after_drift(domain_view(), stale, agreed);
    }
    const bool outside = sample_forces(m_dt, stale, AfterForces::second_half_kick);
    // Partial sums added in thread order (reproducible for a fixed thread count).
    double kinetic = 0;
    for (const ForceAccount& a : m_accounts) {
        kinetic += a.kinetic;
    }
    check_stability(outside, kinetic); // simulation_guard.cpp
}

std::span<const std::uint32_t> Simulation::owned_in(std::size_t begin, std::size_t end) const {
    return indices_in(m_domain->owned_particles(), begin, end);
}

void Simulation::gather_state(bool everywhere) {
    if (m_domain != nullptr) {
        m_domain->gather(domain_view(), everywhere);
    }
}

void Simulation::prepare_forces() {
    claim_full_teams(m_partition.threads()); // every step: the caller's thread may change
    if (!m_forces_ready) {
        update_energy_reference();
        Integrator::reset_forces(m_p, m_gravity, m_partition.threads());
        if (m_domain != nullptr) {
            m_domain->forces_reset(domain_view());
        }
        // With a domain each rank tests its own particles (others' copies differ), and the ranks
        // combine their answers.
        const bool own = m_domain != nullptr && m_domain->particle_mask() != nullptr &&
                         m_neighbours.built_for(m_p.size());
        bool stale = false;
        if (own) {
            const Vec3* x_build = m_neighbours.build_positions().data();
            const double limit2 = m_neighbours.displacement_limit2();
            for (const std::uint32_t i : m_domain->owned_particles()) {
                stale = stale || (m_p.x[i] - x_build[i]).squaredNorm() > limit2;
            }
        } else {
            stale = m_neighbours.needs_rebuild(m_p.x);
        }
        if (m_domain != nullptr) {
            stale = m_domain->after_drift(domain_view(), stale, false);
        }
        sample_forces(0.0, stale, AfterForces::nothing);
        m_forces_ready = true;
    }
}

bool Simulation::sample_forces(double dt, bool stale, AfterForces after) {
    if (m_domain != nullptr && m_domain->pair_mask() == nullptr) {
        stale = true; // the domain's masks come with a rebuild
    }
    if (stale) {
        if (m_domain != nullptr) {
            m_domain->before_rebuild(domain_view());
        }
        // A position made non-finite (or thrown out) by this step's drift would reach the sort
        // and the neighbour build before the end-of-step check: name it here (O(N) per rebuild).
        // A divided domain's before_rebuild made this test on each rank's own particles (their z
        // gather, or own_z where the faces stay), and the copies of others' particles enter
        // neither the sort's grid nor the list.
        const PhaseTimer timer(times_of(m_domain), DomainPhase::guard_sort);
        if (m_domain == nullptr || m_domain->pair_mask() == nullptr) {
            m_guard.check(m_p, 0.0, clock());
        }
        const unsigned every = m_options.sort_every_rebuilds;
        const auto builds = m_neighbours.builds();
        if (every > 0 && builds > 0 && builds % every == 0) {
            sort_particles();
        }
    }
    clear_thread_sums(); // after the sort: it points thread 0 at the (new) force arrays
    if (stale) {
        rebuild_neighbours(); // may close a contact into thread 0's sums
        if (m_domain != nullptr) {
            m_domain->after_rebuild(domain_view());
        }
    }
    if (m_domain == nullptr) {
        const bool outside = force_region(dt, after);
        m_ledger.merge(m_accounts, m_events);
        return outside;
    }
    // Decomposed: the forces on ghosts added to their owners' before the second half kick;
    // the kinetic energy and the guard's test are the run's (in the accounts: thread 0's).
    // The next step's stale test (Integrator::NextDrift) goes with the agreement.
    bool outside = force_region(dt, AfterForces::nothing);
    m_domain->exchange_forces(domain_view());
    double kinetic = 0;
    bool next_stale = false;
    {
        const PhaseTimer timer(times_of(m_domain), DomainPhase::kick);
        const Vec3* x_build = m_neighbours.build_positions().data();
        const double limit2 = m_neighbours.displacement_limit2();
        if (after == AfterForces::second_half_kick) {
            outside = kick_region(x_build, limit2, next_stale);
            for (const ForceAccount& a : m_accounts) {
                kinetic += a.kinetic;
            }
        } else {
            next_stale = Integrator::next_drift_stale(m_p, m_domain->owned_particles(), m_dt,
                                                      x_build, limit2);
        }
    }
    m_domain->agree(domain_view(), outside, kinetic, next_stale);
    m_next_stale = next_stale;
    m_next_stale_agreed = true;
    for (ForceAccount& a : m_accounts) {
        a.kinetic = &a == &m_accounts.front() ? kinetic : 0.0;
    }
    m_ledger.merge(m_accounts, m_events);
    return outside;
}

DomainView Simulation::domain_view() {
    return {m_p,
            m_neighbours,
            m_contacts,
            m_partition,
            m_accounts,
            m_gravity,
            clock(),
            &m_walls,
            &m_guard,
            &m_catalogue,
            [this](std::span<const std::uint32_t> ids) { append_particles(ids); }};
}

bool Simulation::kick_region(const Vec3* x_build, double limit2, bool& next_stale) {
    const int threads = m_partition.threads();
    const std::size_t n = m_p.size();
    bool outside = false;
    bool stale = false;
#pragma omp parallel num_threads(threads) if (threads > 1) reduction(|| : outside, stale)
    {
        const int t = threads > 1 ? omp_get_thread_num() : 0;
        ForceAccount& a = m_accounts[static_cast<std::size_t>(t)];
        const auto [i0, i1] = m_partition.particles(t, n);
        Integrator::NextDrift next{x_build, limit2};
        outside = outside | Integrator::second_kick_owned(m_p, m_walls, owned_in(i0, i1), m_dt,
                                                          a.kinetic, &next);
        stale = stale || next.stale;
    }
    next_stale = stale;
    return outside;
}

void Simulation::clear_thread_sums() {
    for (ForceAccount& a : m_accounts) {
        a.clear_sums();
        a.events.clear();
    }
    point_force_buffers();
}

// Thread 0 sums into the force arrays, the others into buffers of their own, zero between
// force regions (so a change of the particle count keeps them zero).
void Simulation::point_force_buffers() {
    const std::size_t n = m_p.size();
    for (std::size_t t = 0; t < m_accounts.size(); ++t) {
        ForceAccount& a = m_accounts[t];
        if (t == 0) {
            a.force = m_p.f.data();
            a.torque = m_p.t.data();
            continue;
        }
        if (a.own_force.size() != n) {
            a.own_force.resize(n, Vec3::Zero());
            a.own_torque.resize(n, Vec3::Zero());
            release_spare(a.own_force);
            release_spare(a.own_torque);
        }
        a.force = a.own_force.data();
        a.torque = a.own_torque.data();
    }
}

// The new list carries each open contact's history by previous_index(); an open contact missing
// from it (cannot happen while the skin criterion holds) is closed here with its current
// geometry. With balance_by_time the shares are re-chosen from the threads' busy times first.
// With a domain the list covers this rank's slab and halo (list_region), and the records of
// pairs that changed rank are handed over before the pack (hand_over), which names the missing
// contacts of the pairs this rank evaluates.
void Simulation::rebuild_neighbours() {
    if (m_options.balance_by_time && m_partition.threads() > 1) {
        std::vector<double> busy(m_accounts.size());
        for (std::size_t t = 0; t < m_accounts.size(); ++t) {
            busy[t] = m_accounts[t].busy;
            m_accounts[t].busy = 0;
        }
        m_partition.rebalance(busy);
    }
    std::optional<PhaseTimer> timer(std::in_place, times_of(m_domain), DomainPhase::list_build);
    m_contacts.set_aside(m_partition);
    if (m_domain == nullptr) {
        m_neighbours.build(m_p.x, m_p.radius);
    } else { // this rank's slab and halo (domain_hooks.hpp)
        m_neighbours.build(m_p.x, m_p.radius, m_domain->list_region(domain_view()));
    }
    timer.emplace(times_of(m_domain), DomainPhase::carry);
    bool shrunk = false; // (a domain's arrays lost more than an eighth: compact_particles)
    const auto left = m_contacts.carry(m_neighbours.previous_index());
    const auto old_pairs = m_neighbours.previous_pairs();
    auto close = [&](PairIJ pair, TrackedContact& c) {
        const auto [i, j] = pair;
        const Vec3 d = m_p.x[j] - m_p.x[i];
        process_pair(i, j, d, d.squaredNorm(), c, m_dt, m_accounts[0]);
        if (c.history.active) {
            throw InternalError(fmt::format(
                "open contact ({}, {}) is missing from the rebuilt neighbour list", i, j));
        }
    };
    if (m_domain == nullptr) {
        for (std::size_t p = 0; p < left.size(); ++p) {
            if (left[p] != nullptr && left[p]->history.active) {
                close(old_pairs[p], *left[p]);
            }
        }
    } else {
        timer.reset(); // hand_over is the domain's to time
        const auto missing =
            m_domain->hand_over(domain_view(), m_contacts.source(), left, old_pairs);
        timer.emplace(times_of(m_domain), DomainPhase::carry);
        for (const auto& m : missing) {
            close(m.pair, *m.record);
        }
        const auto keep = m_domain->kept_particles(); // this rank's arrays cut to its region
        shrunk = !keep.empty() && compact_particles(keep);
    }
    m_contacts.pack(m_contacts.source(), m_partition, m_neighbours.pairs(), m_p.size());
    if (shrunk) {
        m_contacts.release_spare();
    }
}

// Morton order of the positions on a grid of half the smallest diameter (about half the
// neighbour cutoff, as LAMMPS sorts): neighbours in space become neighbours in memory. Every
// per-particle array moves with its particle; the neighbour list relabels its pairs in place so
// the contact histories stay aligned, and the next build() merges against it as usual.
void Simulation::sort_particles() {
    const double r_min = m_p.min_radius();
    if (m_p.size() < 2 || !std::isfinite(r_min)) {
        return;
    }
    const auto group = m_domain != nullptr ? m_domain->sort_groups(domain_view())
                                           : std::span<const std::uint8_t>();
    const auto order = group.empty() ? spatial_order(m_p.x, r_min) : grouped_order(group, r_min);
    const auto relabel = new_index_of_old(order);
    const int threads = m_partition.threads();
    m_p.permute(order, threads);
    m_contacts.permute_walls(order, threads);
    m_contacts.flip_relabelled(relabel, m_neighbours.pairs(), m_partition);
    m_neighbours.apply_permutation(relabel);
    for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t) {
        m_partition.find_reach(t, m_neighbours.pairs(), m_p.size()); // new labels
    }
    ++m_sorts;
}

// With a domain: the Morton order of the particles of groups below kStaleGroup, on a grid over
// them alone, then by group; the stale copies after them in index order.
std::vector<std::uint32_t> Simulation::grouped_order(std::span<const std::uint8_t> group,
                                                     double cell_size) const {
    std::vector<std::uint32_t> kept;
    std::vector<Vec3> x;
    for (std::size_t i = 0; i < m_p.size(); ++i) {
        if (group[i] < DomainHooks::kStaleGroup) {
            kept.push_back(static_cast<std::uint32_t>(i));
            x.push_back(m_p.x[i]);
        }
    }
    std::vector<std::uint32_t> order;
    order.reserve(m_p.size());
    if (!x.empty()) {
        for (const std::uint32_t k : spatial_order(x, cell_size)) {
            order.push_back(kept[k]);
        }
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return group[a] < group[b]; });
    for (std::size_t i = 0; i < m_p.size(); ++i) {
        if (group[i] >= DomainHooks::kStaleGroup) {
            order.push_back(static_cast<std::uint32_t>(i));
        }
    }
    return order;
}

// Parallel structure (force_account.hpp): the pair list split into one range per thread, then
// the threads' force buffers added in thread order, then the walls split by particle (a wall
// contact touches its own particle only), then the second half kick: a particle's force is
// final once its own thread has added the other threads' buffers and its wall contacts. An
// error inside the region is kept per thread and rethrown after it (EnergyLedger::merge), the
// first thread's first. Writes: thread t writes its pair range's slots and table, its own force
// buffer (thread 0: the force arrays) within its pair reach, its account; after the barrier,
// the force arrays, velocities, wall records and its buffer's reach only for its particles.
bool Simulation::force_region(double dt, AfterForces after) {
    const int threads = m_partition.threads();
    const bool timed = m_options.balance_by_time && threads > 1;
    const std::size_t n = m_p.size();
    DomainTimes* const profile = times_of(m_domain);
    bool outside = false;
#pragma omp parallel num_threads(threads) if (threads > 1) reduction(|| : outside)
    {
        const int t = threads > 1 ? omp_get_thread_num() : 0;
        const auto ut = static_cast<std::size_t>(t);
        ForceAccount& a = m_accounts[ut];
        double start = timed ? omp_get_wtime() : 0.0;
        { // (scoped timers, not an optional one: GCC 12 under the sanitizers warns of the latter)
            const PhaseTimer phase(t == 0 ? profile : nullptr, DomainPhase::pair_loop);
            pair_range(m_partition.pair_begin(ut), m_partition.pair_end(ut), m_contacts.tables[ut],
                       a, dt);
        }
        if (timed) {
            a.busy += omp_get_wtime() - start;
        }
        if (threads > 1) {
#pragma omp barrier
        }
        start = timed ? omp_get_wtime() : 0.0;
        const auto [i0, i1] = m_partition.particles(t, n);
        add_thread_forces(i0, i1);
        if (m_domain != nullptr) { // the ghosts' forces are whole: they travel during the walls
            if (threads > 1) {
#pragma omp barrier
            }
#pragma omp master
            m_domain->post_ghost_forces(domain_view());
        }
        const PhaseTimer phase(t == 0 ? profile : nullptr, DomainPhase::wall_loop);
        if (!a.failure) {
            wall_range(i0, i1, a, dt);
        }
        if (after == AfterForces::second_half_kick && !a.failure) {
            outside = outside | Integrator::second_kick(m_p, m_walls, i0, i1, m_dt, a.kinetic);
        }
        if (timed) {
            a.busy += omp_get_wtime() - start;
        }
    }
    for (ForceAccount& a : m_accounts) { // the wall contacts opened and closed, in thread order
        m_contacts.walls.settle(a.opened_walls, a.closed_walls);
        a.fresh_wall = TrackedWallContact{}; // (a failure may have left it half evaluated)
    }
    return outside;
}

// Thread t ≥ 1 wrote its pair forces only within its reach (zero elsewhere): the sum reads that
// span of its buffer, and clears what it read.
void Simulation::add_thread_forces(std::size_t begin, std::size_t end) {
    const Vec3 zero = Vec3::Zero();
    for (std::size_t t = 1; t < m_accounts.size(); ++t) {
        ForceAccount& a = m_accounts[t];
        const auto [low, high] = m_partition.reach(t);
        for (std::size_t i = std::max(begin, low); i < std::min(end, high); ++i) {
            m_p.f[i] += a.own_force[i];
            m_p.t[i] += a.own_torque[i];
            a.own_force[i] = zero;
            a.own_torque[i] = zero;
        }
    }
}

} // namespace drumbeat::sim
