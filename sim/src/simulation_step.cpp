// Force evaluation, contact bookkeeping and the stability guard of Simulation (the spatial
// re-sort is in simulation_sort.cpp).
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "drumbeat/sim/stability_error.hpp"
#include "hot_clones.hpp"
#include "wall_contact_law.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <omp.h>
#include <utility>

namespace drumbeat::sim {

void Simulation::prepare_accounts() {
    const std::size_t n = m_x.size();
    for (std::size_t t = 0; t < m_accounts.size(); ++t) {
        ForceAccount& a = m_accounts[t];
        a.clear_sums();
        a.events.clear();
        if (t == 0) {
            a.force = m_f.data();
            a.torque = m_t.data();
            continue;
        }
        if (a.own_force.size() != n) {
            a.own_force.assign(n, Vec3::Zero());
            a.own_torque.assign(n, Vec3::Zero());
        }
        a.force = a.own_force.data();
        a.torque = a.own_torque.data();
    }
}

void Simulation::reset_forces() {
    const Vec3 zero = Vec3::Zero();
    const int threads = m_threads;
    const std::size_t n = m_x.size();
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        m_f[i] = m_mass[i] * m_gravity;
        m_t[i] = zero;
    }
}

// Parallel structure (force_account.hpp): the pair list split into one range per thread, then
// the threads' force buffers added in thread order, then the walls split by particle (a wall
// contact touches its own particle only). An error inside the region is caught per thread and
// rethrown after it, the first thread's first. The forces start from gravity alone (set by
// reset_forces() or by the step's drift pass).
bool Simulation::compute_forces(double dt, bool stale_list, bool finish) {
    const int threads = m_threads;
    const bool rebuild = stale_list;
    if (rebuild) {
        // A position made non-finite (or thrown out) by this step's drift would reach the sort
        // and the neighbour build before the end-of-step check: name it here (O(N) per rebuild).
        check_state(0.0);
    }
    const unsigned every = m_options.sort_every_rebuilds;
    const auto builds = m_neighbours.builds();
    if (rebuild && every > 0 && builds > 0 && builds % every == 0) {
        sort_particles(); // before prepare_accounts(): the sort reallocates the force arrays
    }
    prepare_accounts();
    const bool timed = m_options.balance_by_time && threads > 1;
    if (rebuild) {
        if (timed) {
            rebalance(); // the shares of the new split
        }
        rebuild_pairs(); // and the thread split (pack_contacts)
    }
    bool bad = false;
#pragma omp parallel num_threads(threads) if (threads > 1) reduction(|| : bad)
    {
        const int t = threads > 1 ? omp_get_thread_num() : 0;
        ForceAccount& a = m_accounts[static_cast<std::size_t>(t)];
        const std::size_t p0 = m_pair_split[static_cast<std::size_t>(t)];
        const std::size_t p1 = m_pair_split[static_cast<std::size_t>(t) + 1];
        double start = timed ? omp_get_wtime() : 0.0;
        pair_range(p0, p1, m_contact_tables[static_cast<std::size_t>(t)], a, dt);
        if (timed) {
            a.busy += omp_get_wtime() - start;
        }
        if (threads > 1) {
#pragma omp barrier
        }
        start = timed ? omp_get_wtime() : 0.0;
        const auto [i0, i1] = particle_range(t);
        add_thread_forces(i0, i1);
        if (!a.failure) {
            wall_range(i0, i1, a, dt);
        }
        if (finish && !a.failure) {
            bad = bad | second_kick(i0, i1, a.kinetic);
        }
        if (timed) {
            a.busy += omp_get_wtime() - start;
        }
    }
    merge_accounts();
    return bad;
}

// Two passes: the candidates that touch or were touching are listed first (positions, radii
// and slots only, all in cache after the spatial sort), then evaluated with their records
// prefetched a few pairs ahead. The records of this range sit in its own table in pair order
// (simulation_contacts.cpp), so the second pass walks them forwards; a pair that starts to touch
// takes a released slot or a new one at the end, and gives it back when it separates.
DRUMBEAT_HOT_CLONES
void Simulation::pair_range(std::size_t begin, std::size_t end, ContactTable& table,
                            ForceAccount& a, double dt) noexcept {
    try { // nothing may unwind through a clone (hot_clones.hpp)
        pair_loop(begin, end, table, a, dt);
    } catch (...) {
        a.failure = std::current_exception();
    }
}

inline void Simulation::pair_loop(std::size_t begin, std::size_t end, ContactTable& table,
                                  ForceAccount& a, double dt) {
    const auto pairs = m_neighbours.pairs();
    const Vec3* x = m_x.data();
    const double* radius = m_radius.data();
    std::int32_t* slot = m_pair_slot.data();
    std::vector<std::uint32_t>& todo = a.touching;
    if (todo.size() < end - begin) {
        todo.resize(end - begin);
    }
    // Branch-free: every candidate is written, the count advances for the listed ones only.
    std::size_t count = 0;
    for (std::size_t k = begin; k < end; ++k) {
        const auto [i, j] = pairs[k];
        const double r_sum = radius[i] + radius[j];
        todo[count] = static_cast<std::uint32_t>(k);
        count += static_cast<std::size_t>(((x[j] - x[i]).squaredNorm() < r_sum * r_sum) |
                                          (slot[k] >= 0));
    }
    if (!m_options.pair_batches) {
        listed_pairs_one_by_one(count, table, a, dt);
    } else {
        listed_pairs_batched(count, table, a, dt);
    }
}

namespace {
constexpr std::size_t kRecordLines = 4; // a TrackedContact (simulation.hpp)
inline void prefetch_lines(const void* record, std::size_t lines) {
    const char* at = static_cast<const char*>(record);
    for (std::size_t line = 0; line < lines; ++line) {
        __builtin_prefetch(at + 64 * line, 1);
    }
}
} // namespace

// One pair at a time through ContactModel::evaluate (SimulationOptions::pair_batches off).
inline void Simulation::listed_pairs_one_by_one(std::size_t count, ContactTable& table,
                                                ForceAccount& a, double dt) {
    static_assert(sizeof(TrackedContact) == 64 * kRecordLines);
    const auto pairs = m_neighbours.pairs();
    std::int32_t* slot = m_pair_slot.data();
    const std::uint32_t* todo = a.touching.data();
    constexpr std::size_t kAhead = 4;
    for (std::size_t m = 0; m < count; ++m) {
        if (m + kAhead < count && slot[todo[m + kAhead]] >= 0) {
            const auto ahead = static_cast<std::size_t>(slot[todo[m + kAhead]]);
            prefetch_lines(table.records.data() + ahead, kRecordLines);
        }
        const std::size_t k = todo[m];
        const auto [i, j] = pairs[k];
        const Vec3 d = m_x[j] - m_x[i];
        const std::uint32_t s =
            slot[k] >= 0 ? static_cast<std::uint32_t>(slot[k]) : table.acquire();
        TrackedContact& c = table.records[s];
        pair_kernel(i, j, d, d.squaredNorm(), c, dt, a);
        if (c.history.active) {
            slot[k] = static_cast<std::int32_t>(s);
        } else {
            table.release(s);
            slot[k] = -1;
        }
    }
}

// ContactBatch::kLanes listed pairs at a time: their state gathered into the batch's lanes
// (the records of the next batch prefetched meanwhile), evaluated in SIMD registers, and
// scattered back in pair order, so forces add up in the same order as one by one. A pair that
// starts to touch takes its record only once it is known to touch.
inline void Simulation::listed_pairs_batched(std::size_t count, ContactTable& table,
                                             ForceAccount& a, double dt) {
    constexpr std::size_t kLanes = ContactBatch::kLanes;
    const auto pairs = m_neighbours.pairs();
    std::int32_t* slot = m_pair_slot.data();
    const std::uint32_t* todo = a.touching.data();
    const std::size_t n_species = m_scene.species.size();
    const schema::RollingModel rolling = m_model.rolling_model();
    const bool clamp = m_model.clamp_tension();
    ContactBatch& b = a.batch;
    std::array<std::uint8_t, kLanes> lane_pair{};
    for (std::size_t m0 = 0; m0 < count; m0 += kLanes) {
        const std::size_t lanes = std::min(kLanes, count - m0);
        for (std::size_t l = 0; l < lanes; ++l) {
            const std::size_t m = m0 + l;
            if (m + kLanes < count && slot[todo[m + kLanes]] >= 0) {
                const auto ahead = static_cast<std::size_t>(slot[todo[m + kLanes]]);
                prefetch_lines(table.records.data() + ahead, kRecordLines);
            }
            const std::size_t k = todo[m];
            const auto [i, j] = pairs[k];
            const std::uint8_t pair = m_pair_of[m_species[i] * n_species + m_species[j]];
            lane_pair[l] = pair;
            const PairProperties& p = m_props[pair];
            for (int c = 0; c < 3; ++c) {
                b.d[c][l] = m_x[j][c] - m_x[i][c];
                b.v_1[c][l] = m_v[i][c];
                b.w_1[c][l] = m_w[i][c];
                b.v_2[c][l] = m_v[j][c];
                b.w_2[c][l] = m_w[j][c];
            }
            b.r_1[l] = m_radius[i];
            b.r_2[l] = m_radius[j];
            b.load_properties(l, p);
            if (slot[k] >= 0) {
                b.load_history(l, table.records[static_cast<std::size_t>(slot[k])].history);
            } else {
                b.load_history(l, ContactHistory{});
            }
        }
        b.evaluate(rolling, clamp, dt);
        for (std::size_t l = 0; l < lanes; ++l) {
            const std::size_t k = todo[m0 + l];
            const auto [i, j] = pairs[k];
            const bool was_open = slot[k] >= 0;
            const bool touching = b.overlap[l] > 0.0;
            if (!was_open && !touching) {
                continue; // listed by the distance test, apart by rounding: nothing happened
            }
            const std::uint32_t s =
                was_open ? static_cast<std::uint32_t>(slot[k]) : table.acquire();
            TrackedContact& c = table.records[s];
            b.store_history(l, c.history);
            scatter_lane(b, l, i, j, lane_pair[l], c.episode, was_open, a);
            if (touching) {
                slot[k] = static_cast<std::int32_t>(s);
            } else {
                table.release(s);
                slot[k] = -1;
            }
        }
    }
}

// One evaluated lane, handed to the follow-up of every contact (apply_contact).
inline void Simulation::scatter_lane(const ContactBatch& b, std::size_t l, std::uint32_t i,
                                     std::uint32_t j, std::uint8_t pair, ContactEpisode& episode,
                                     bool was_open, ForceAccount& a) {
    ContactForce f;
    f.force = Vec3(b.force[0][l], b.force[1][l], b.force[2][l]);
    f.torque_1 = Vec3(b.torque_1[0][l], b.torque_1[1][l], b.torque_1[2][l]);
    f.torque_2 = Vec3(b.torque_2[0][l], b.torque_2[1][l], b.torque_2[2][l]);
    f.approach_speed = b.approach_speed[l];
    f.elastic_energy = b.elastic_energy[l];
    f.dissipated_normal = b.dissipated_normal[l];
    f.dissipated_tangential = b.dissipated_tangential[l];
    f.dissipated_rolling = b.dissipated_rolling[l];
    f.elastic_residual = b.elastic_residual[l];
    const double overlap = b.overlap[l];
    const bool touching = overlap > 0.0;
    f.in_contact = touching;
    f.opened = touching && !was_open;
    f.closed = !touching && was_open;
    const Vec3 n(b.normal[0][l], b.normal[1][l], b.normal[2][l]);
    apply_contact<false>(i, j, f, n, overlap, pair, episode, a);
}

// Thread t ≥ 1 wrote its pair forces only within m_pair_reach[t] (zero elsewhere): the sum
// reads that span of its buffer, and clears what it read.
void Simulation::add_thread_forces(std::size_t begin, std::size_t end) {
    const Vec3 zero = Vec3::Zero();
    for (std::size_t t = 1; t < m_accounts.size(); ++t) {
        ForceAccount& a = m_accounts[t];
        const auto [low, high] = m_pair_reach[t];
        for (std::size_t i = std::max(begin, low); i < std::min(end, high); ++i) {
            m_f[i] += a.own_force[i];
            m_t[i] += a.own_torque[i];
            a.own_force[i] = zero;
            a.own_torque[i] = zero;
        }
    }
}

// Walls: most particles touch none. The gates below are the overlap tests of
// DrumWalls::contact without its square root (cylinder: ρ + r > R ⇔ ρ² > (R − r)²), so only
// touching particles and open contacts (which must see their separation) are evaluated. As for
// the pairs, the particles to evaluate are listed first and their wall records (one per wall,
// 280 bytes, scattered through a 12 MB array on the paper scene) prefetched a few ahead.
DRUMBEAT_HOT_CLONES
void Simulation::wall_range(std::size_t begin, std::size_t end, ForceAccount& a,
                            double dt) noexcept {
    try { // nothing may unwind through a clone (hot_clones.hpp)
        wall_loop(begin, end, a, dt);
    } catch (...) {
        a.failure = std::current_exception();
    }
}

inline void Simulation::wall_loop(std::size_t begin, std::size_t end, ForceAccount& a, double dt) {
    const double big_r = m_walls.radius();
    const double length = m_walls.length();
    a.force = m_f.data();
    a.torque = m_t.data();
    std::vector<std::uint32_t>& todo = a.at_walls;
    todo.clear();
    for (std::size_t k = begin; k < end; ++k) {
        const Vec3& x = m_x[k];
        const double r = m_radius[k];
        const double reach = big_r - r;
        const unsigned open = m_wall_active[k];
        const bool cylinder =
            (open & 1U) != 0 || reach <= 0.0 || x.x() * x.x() + x.y() * x.y() > reach * reach;
        const bool low = (open & 2U) != 0 || x.z() < r;
        const bool high = (open & 4U) != 0 || x.z() + r > length;
        const unsigned mask = (cylinder ? 1U : 0U) | (low ? 2U : 0U) | (high ? 4U : 0U);
        if (mask != 0) {
            todo.push_back(static_cast<std::uint32_t>(8 * k + mask));
        }
    }
    constexpr std::size_t kAhead = 4;
    constexpr std::size_t kRecordLines = (sizeof(TrackedWallContact) + 63) / 64;
    for (std::size_t m = 0; m < todo.size(); ++m) {
        if (m + kAhead < todo.size()) {
            const std::uint32_t next = todo[m + kAhead];
            const auto& w = m_wall_contacts[next / 8];
            for (std::size_t wall = 0; wall < kWallCount; ++wall) {
                if ((next & (1U << wall)) != 0) {
                    const char* record = reinterpret_cast<const char*>(&w[wall]);
                    for (std::size_t line = 0; line <= kRecordLines; ++line) {
                        __builtin_prefetch(record + 64 * line, 1);
                    }
                }
            }
        }
        const std::uint32_t i = todo[m] / 8;
        const unsigned mask = todo[m] % 8;
        // A wall left out of the mask was not open, and stays closed: only the evaluated
        // records are read (the others may not be in cache).
        auto& w = m_wall_contacts[i];
        unsigned still_open = 0;
        for (std::size_t wall = 0; wall < kWallCount; ++wall) {
            if ((mask & (1U << wall)) != 0) {
                process_wall(i, static_cast<WallKind>(wall), w[wall], dt, a);
                still_open |= w[wall].history.active ? 1U << wall : 0U;
            }
        }
        m_wall_active[i] = static_cast<std::uint8_t>(still_open);
    }
}

void Simulation::merge_accounts() {
    std::exception_ptr failure;
    m_elastic = 0;
    m_drum_torque = 0;
    for (ForceAccount& a : m_accounts) {
        if (a.failure && !failure) {
            failure = a.failure;
        }
        m_dissipated += a.dissipated;
        m_residual += a.residual;
        m_elastic += a.elastic;
        m_drive_work += a.drive_work;
        m_drum_torque += a.drum_torque;
        for (const PendingEvent& e : a.events) {
            m_events.push(e.event, e.ids, e.energy);
        }
        a.events.clear();
    }
    if (failure) {
        for (std::size_t t = 1; t < m_accounts.size(); ++t) {
            m_accounts[t].own_force.clear(); // re-zeroed by the next prepare_accounts()
            m_accounts[t].own_torque.clear();
        }
        std::rethrow_exception(failure);
    }
}

// d = x_j − x_i, dist2 = |d|²; called for touching pairs and for open contacts only. Every
// input is read before the first store: Eigen's SSE stores may alias anything, so a member read
// after one is reloaded through `this` (measured: ~10 % of this function's instructions).
void Simulation::process_pair(std::uint32_t i, std::uint32_t j, const Vec3& d, double dist2,
                              TrackedContact& c, double dt, ForceAccount& a) {
    pair_kernel(i, j, d, dist2, c, dt, a);
}

inline void Simulation::pair_kernel(std::uint32_t i, std::uint32_t j, const Vec3& d, double dist2,
                                    TrackedContact& c, double dt, ForceAccount& a) {
    const auto pair = m_pair_of[m_species[i] * m_scene.species.size() + m_species[j]];
    const double dist = std::sqrt(dist2);
    ContactGeometry g;
    g.normal = dist > 0.0 ? Vec3(d * (1.0 / dist)) : Vec3(Vec3::UnitX());
    g.overlap = (m_radius[i] + m_radius[j]) - dist;
    g.lever_1 = m_radius[i];
    g.lever_2 = m_radius[j];
    g.velocity_1 = m_v[i];
    g.omega_1 = m_w[i];
    g.velocity_2 = m_v[j];
    g.omega_2 = m_w[j];
    const ContactForce f = m_model.evaluate(m_props[pair], g, c.history, dt);
    apply_contact<false>(i, j, f, g.normal, g.overlap, pair, c.episode, a);
}

// The follow-up of every evaluated contact: body 2 is particle j, or the drum wall (kWall, j
// unused). Forces and torques added, the overlap bound checked, the energies and events
// accounted. Every input is read before the first store: Eigen's SSE stores may alias
// anything, so a member read after one is reloaded through `this`.
template <bool kWall>
inline void Simulation::apply_contact(std::uint32_t i, std::uint32_t j, const ContactForce& f,
                                      const Vec3& normal, double overlap, std::uint8_t pair,
                                      ContactEpisode& episode, ForceAccount& a) {
    const double r_i = m_radius[i];
    const double r_min = kWall ? r_i : std::min(r_i, m_radius[j]);
    const double overlap_bound = m_options.overlap_limit * r_min;
    const Vec3 x_i = m_x[i];
    const schema::EventIds ids{m_id[i], kWall ? schema::kWallId : m_id[j]};
    Vec3* const force = a.force;
    Vec3* const torque = a.torque;
    if constexpr (!kWall) {
        force[j] += f.force;
    }
    force[i] -= f.force;
    torque[i] += f.torque_1;
    if constexpr (!kWall) {
        torque[j] += f.torque_2;
    }
    if (overlap > overlap_bound) {
        fail_overlap(ids, overlap, r_min);
    }
    const Vec3 point = x_i + (r_i - 0.5 * overlap) * normal;
    account(episode, f, point, pair, ids, a);
}

void Simulation::fail_overlap(schema::EventIds ids, double overlap, double r_min) const {
    const bool wall = ids.second == schema::kWallId;
    const std::string bodies = wall ? fmt::format("particle {} with the drum wall", ids.first)
                                    : fmt::format("particles {} and {}", ids.first, ids.second);
    fail(static_cast<int>(StabilityFailure::overlap), ids.first,
         fmt::format("overlap of {} is {:.3g} m = {:.2f} % of {} (limit {:.2f} %)", bodies, overlap,
                     100.0 * overlap / r_min, wall ? "its radius" : "the smaller radius",
                     100.0 * m_options.overlap_limit),
         "raise the stiffness (/stiffness/shear_modulus) or lower /time/step_fraction");
}

inline void Simulation::process_wall(std::uint32_t i, WallKind wall, TrackedWallContact& c,
                                     double dt, ForceAccount& a) {
    const WallContact wc = m_walls.contact(wall, m_x[i], m_radius[i]);
    if (!c.history.active && wc.overlap <= 0.0) {
        return;
    }
    ContactGeometry g;
    g.normal = wc.normal;
    g.overlap = wc.overlap;
    g.lever_1 = m_radius[i];
    g.lever_2 = 0.0;
    g.velocity_1 = m_v[i];
    g.omega_1 = m_w[i];
    g.velocity_2 = DrumWalls::velocity(m_omega, wc.point);
    g.omega_2 = Vec3(0.0, 0.0, m_omega);
    const auto pair = m_wall_of[m_species[i]];
    const WallContactLaw law(m_model.rolling_model(), m_model.clamp_tension());
    const ContactForce f = law.evaluate(m_props[pair], g, c.history, dt);
    a.drive_work -= f.work_on_2;
    a.drum_torque -= (wc.point.cross(f.force) + f.torque_2).z();
    apply_contact<true>(i, i, f, g.normal, g.overlap, pair, c.episode, a);
}

inline void Simulation::account(ContactEpisode& episode, const ContactForce& f, const Vec3& point,
                                std::uint8_t pair, schema::EventIds ids, ForceAccount& a) const {
    a.dissipated.normal += f.dissipated_normal;
    a.dissipated.tangential += f.dissipated_tangential;
    a.dissipated.rolling += f.dissipated_rolling;
    a.residual += f.elastic_residual;
    a.elastic += f.elastic_energy;
    if (f.opened) {
        episode.begin(m_time, f.approach_speed);
    }
    episode.add(f.dissipated_normal, f.dissipated_tangential, f.dissipated_rolling, point);
    if (f.closed) {
        const double e = episode.energy();
        a.events.push_back(
            {episode.take_event(m_time, schema::EventKind::closed, pair, point), ids, e});
        return;
    }
    const double interval = m_scene.output.segment_interval;
    if (interval > 0.0 && m_time - episode.segment_start >= interval - 0.5 * m_dt) {
        const double e = episode.energy();
        a.events.push_back(
            {episode.take_event(m_time, schema::EventKind::segment, pair, point), ids, e});
    }
}

void Simulation::check_state(double kinetic) {
    for (std::size_t i = 0; i < m_x.size(); ++i) {
        if (!m_x[i].allFinite() || !m_v[i].allFinite() || !m_w[i].allFinite()) {
            fail(static_cast<int>(StabilityFailure::non_finite), m_id[i],
                 fmt::format("particle {} has a non-finite position or velocity", m_id[i]),
                 "lower /time/step_fraction (the integration diverged)");
        }
        if (!m_walls.contains(m_x[i])) {
            fail(static_cast<int>(StabilityFailure::escaped), m_id[i],
                 fmt::format("particle {} at ({:.4g}, {:.4g}, {:.4g}) m left the drum", m_id[i],
                             m_x[i].x(), m_x[i].y(), m_x[i].z()),
                 "lower /time/step_fraction or raise the stiffness; check explicit positions");
        }
    }
    if (kinetic > m_energy_limit) {
        std::size_t fastest = 0;
        for (std::size_t i = 1; i < m_x.size(); ++i) {
            if (m_v[i].squaredNorm() > m_v[fastest].squaredNorm()) {
                fastest = i;
            }
        }
        fail(static_cast<int>(StabilityFailure::runaway_energy),
             m_x.empty() ? -1 : static_cast<std::int64_t>(m_id[fastest]),
             fmt::format("kinetic energy {:.4g} J exceeds the bound {:.4g} J (fastest particle {} "
                         "at {:.3g} m/s)",
                         kinetic, m_energy_limit, m_x.empty() ? 0 : m_id[fastest],
                         m_x.empty() ? 0.0 : m_v[fastest].norm()),
             "lower /time/step_fraction (energy is being created by the integration)");
    }
}

void Simulation::fail(int failure, std::int64_t particle, const std::string& what,
                      const std::string& advice) const {
    // A scene with an explicit time.step ignores time.step_fraction: name the key that acts.
    std::string hint = advice;
    if (m_scene.time.step) {
        const std::string fraction = "/time/step_fraction";
        for (auto at = hint.find(fraction); at != std::string::npos; at = hint.find(fraction, at)) {
            hint.replace(at, fraction.size(), "/time/step (set explicitly in this scene)");
            at += fraction.size();
        }
    }
    throw StabilityError(
        static_cast<StabilityFailure>(failure), m_time, m_steps, particle,
        fmt::format("simulation unstable at t = {:.6g} s (step {}, dt = {:.4g} s): {}; {}", m_time,
                    m_steps, m_dt, what, hint));
}

} // namespace drumbeat::sim
