// The force loop over the pair list (Simulation::force_region, simulation_step.cpp): one
// thread's range of pairs, one by one or in SIMD batches of the one contact law.
#include "contact_follow_up.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "hot_clones.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>

namespace drumbeat::sim {

// Two passes: the candidates that touch or were touching are listed first (positions, radii
// and slots only, all in cache after the spatial sort), then evaluated with their records
// prefetched a few pairs ahead. The records of this range sit in its own table in pair order
// (contact_store.hpp), so the second pass walks them forwards; a pair that starts to touch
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
    const Vec3* x = m_p.x.data();
    const double* radius = m_p.radius.data();
    std::int32_t* slot = m_contacts.slot.data();
    std::vector<std::uint32_t>& todo = a.touching;
    if (todo.size() < end - begin) {
        todo.resize(end - begin);
    }
    // Branch-free: every candidate is written, the count advances for the listed ones only.
    std::size_t count = 0;
    if (m_domain == nullptr || m_domain->pair_mask() == nullptr) {
        for (std::size_t k = begin; k < end; ++k) {
            const auto [i, j] = pairs[k];
            const double r_sum = radius[i] + radius[j];
            todo[count] = static_cast<std::uint32_t>(k);
            count += static_cast<std::size_t>(((x[j] - x[i]).squaredNorm() < r_sum * r_sum) |
                                              (slot[k] >= 0));
        }
    } else { // decomposed (domain_hooks.hpp): this rank's pairs of [begin, end) only
        const auto mine = m_domain->evaluated_pairs();
        const auto* first = std::lower_bound(mine.data(), mine.data() + mine.size(), begin);
        const auto* last = std::lower_bound(first, mine.data() + mine.size(), end);
        for (const auto* at = first; at != last; ++at) {
            const std::size_t k = *at;
            const auto [i, j] = pairs[k];
            const double r_sum = radius[i] + radius[j];
            todo[count] = static_cast<std::uint32_t>(k);
            count += static_cast<std::size_t>(((x[j] - x[i]).squaredNorm() < r_sum * r_sum) |
                                              (slot[k] >= 0));
        }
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
    std::int32_t* slot = m_contacts.slot.data();
    const std::uint32_t* todo = a.touching.data();
    constexpr std::size_t kAhead = 4;
    for (std::size_t m = 0; m < count; ++m) {
        if (m + kAhead < count && slot[todo[m + kAhead]] >= 0) {
            const auto ahead = static_cast<std::size_t>(slot[todo[m + kAhead]]);
            prefetch_lines(table.records.data() + ahead, kRecordLines);
        }
        const std::size_t k = todo[m];
        const auto [i, j] = pairs[k];
        const Vec3 d = m_p.x[j] - m_p.x[i];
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
    std::int32_t* slot = m_contacts.slot.data();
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
            const std::uint8_t pair = m_pair_of[m_p.species[i] * n_species + m_p.species[j]];
            lane_pair[l] = pair;
            const PairProperties& p = m_props[pair];
            for (int c = 0; c < 3; ++c) {
                b.d[c][l] = m_p.x[j][c] - m_p.x[i][c];
                b.v_1[c][l] = m_p.v[i][c];
                b.w_1[c][l] = m_p.w[i][c];
                b.v_2[c][l] = m_p.v[j][c];
                b.w_2[c][l] = m_p.w[j][c];
            }
            b.r_1[l] = m_p.radius[i];
            b.r_2[l] = m_p.radius[j];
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

// d = x_j − x_i, dist2 = |d|²; called for touching pairs and for open contacts only. Every
// input is read before the first store: Eigen's SSE stores may alias anything, so a member read
// after one is reloaded through `this`.
void Simulation::process_pair(std::uint32_t i, std::uint32_t j, const Vec3& d, double dist2,
                              TrackedContact& c, double dt, ForceAccount& a) {
    pair_kernel(i, j, d, dist2, c, dt, a);
}

inline void Simulation::pair_kernel(std::uint32_t i, std::uint32_t j, const Vec3& d, double dist2,
                                    TrackedContact& c, double dt, ForceAccount& a) {
    const auto pair = m_pair_of[m_p.species[i] * m_scene.species.size() + m_p.species[j]];
    const double dist = std::sqrt(dist2);
    ContactGeometry g;
    g.normal = dist > 0.0 ? Vec3(d * (1.0 / dist)) : Vec3(Vec3::UnitX());
    g.overlap = (m_p.radius[i] + m_p.radius[j]) - dist;
    g.lever_1 = m_p.radius[i];
    g.lever_2 = m_p.radius[j];
    g.velocity_1 = m_p.v[i];
    g.omega_1 = m_p.w[i];
    g.velocity_2 = m_p.v[j];
    g.omega_2 = m_p.w[j];
    const ContactForce f = m_model.evaluate(m_props[pair], g, c.history, dt);
    apply_contact<false>(i, j, f, g.normal, g.overlap, pair, c.episode, a);
}

void Simulation::fail_overlap(schema::EventIds ids, double overlap, double r_min) const {
    m_guard.fail_overlap(ids, overlap, r_min, clock());
}

} // namespace drumbeat::sim
