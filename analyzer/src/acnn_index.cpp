#include "drumbeat/analyzer/acnn_index.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>
#include <random>

namespace drumbeat::analyzer {

AcnnIndex::AcnnIndex(const schema::RunMeta& meta, AcnnOptions options)
    : m_options(options), m_particles(meta),
      m_grid(options.grid, meta.drum_diameter, meta.drum_length) {
    if (options.repeats < 1 || options.repeats > kMaxAcnnRepeats) {
        throw ConfigError("--repeats", fmt::format("{} random relabellings; allowed: 1..{}",
                                                   options.repeats, kMaxAcnnRepeats));
    }
    if (options.method == AcnnMethod::r2 && options.grid.kind != GridKind::cartesian) {
        throw ConfigError("--method", "ACNN R2 needs a Cartesian grid (its (i, j) columns)");
    }
}

double AcnnIndex::measure(const std::vector<Placed>& at, const std::vector<Body>& bodies,
                          const std::vector<std::size_t>& perm, double phi_bar,
                          const std::vector<std::vector<std::size_t>>& columns) const {
    if (m_options.method == AcnnMethod::r1) {
        const auto nz = static_cast<std::size_t>(m_grid.n_z());
        std::vector<double> excess(nz, 0.0); // V_Mk − φ̄ V_k
        double total = 0.0;
        for (std::size_t q = 0; q < at.size(); ++q) {
            const Body& b = bodies[perm[q]];
            excess[static_cast<std::size_t>(at[q].slab)] +=
                (b.media ? 1.0 - phi_bar : -phi_bar) * b.volume;
            total += b.volume;
        }
        const double zc = 0.5 * m_grid.length();
        double sum = 0.0;
        for (std::size_t k = 0; k < nz; ++k) {
            const double zk = (static_cast<double>(k) + 0.5) * m_grid.axial_cell_size();
            sum += excess[k] * std::abs(zk - zc);
        }
        return total > 0.0 ? std::abs(sum) / total : 0.0;
    }
    // R2: per column (positions sorted by z), distance to the nearest unlike neighbour.
    constexpr double inf = std::numeric_limits<double>::infinity();
    double weighted = 0.0;
    double weight = 0.0;
    std::vector<double> delta;
    for (const auto& col : columns) {
        delta.assign(col.size(), inf);
        double last[2] = {-inf, -inf}; // last z of abrasive (0) and media (1)
        for (std::size_t r = 0; r < col.size(); ++r) {
            const bool m = bodies[perm[col[r]]].media;
            const double z = at[col[r]].z;
            delta[r] = z - last[m ? 0 : 1];
            last[m ? 1 : 0] = z;
        }
        double next[2] = {inf, inf};
        for (std::size_t r = col.size(); r-- > 0;) {
            const bool m = bodies[perm[col[r]]].media;
            const double z = at[col[r]].z;
            delta[r] = std::min(delta[r], next[m ? 0 : 1] - z);
            next[m ? 1 : 0] = z;
        }
        for (std::size_t r = 0; r < col.size(); ++r) {
            if (std::isfinite(delta[r])) {
                const double v = bodies[perm[col[r]]].volume;
                weighted += v * delta[r];
                weight += v;
            }
        }
    }
    return weight > 0.0 ? weighted / weight : 0.0;
}

AcnnResult AcnnIndex::evaluate(const schema::Frame& frame) const {
    frame.validate(m_particles.size());
    AcnnResult res;
    res.time = frame.time;
    const auto nz = static_cast<std::size_t>(m_grid.n_z());
    const double zc = 0.5 * m_grid.length();
    std::vector<Placed> at;
    std::vector<Body> bodies;
    for (std::size_t p = 0; p < m_particles.size(); ++p) {
        if (!m_particles.counted(p)) {
            continue;
        }
        const float* x = &frame.position[3 * p];
        const std::int32_t c = m_grid.cell_of(x[0], x[1], x[2]);
        if (c < 0) {
            ++res.outside;
            continue;
        }
        const int k = m_grid.k_of(c);
        const double zk = (k + 0.5) * m_grid.axial_cell_size();
        at.push_back({static_cast<double>(x[2]), std::abs(zk - zc), k, c / m_grid.n_z()});
        bodies.push_back({m_particles.is_media(p), m_particles.volume(p)});
    }
    res.particles = at.size();

    // Profile and species totals with the actual labels.
    std::vector<double> vm(nz, 0.0);
    std::vector<double> vt(nz, 0.0);
    double v_media = 0.0;
    double v_total = 0.0;
    double dm = 0.0;
    double da = 0.0;
    for (std::size_t q = 0; q < at.size(); ++q) {
        const auto k = static_cast<std::size_t>(at[q].slab);
        vt[k] += bodies[q].volume;
        v_total += bodies[q].volume;
        if (bodies[q].media) {
            vm[k] += bodies[q].volume;
            v_media += bodies[q].volume;
            dm += bodies[q].volume * at[q].d;
        } else {
            da += bodies[q].volume * at[q].d;
        }
    }
    for (std::size_t k = 0; k < nz; ++k) {
        res.slab_centre.push_back((static_cast<double>(k) + 0.5) * m_grid.axial_cell_size());
        res.media_fraction.push_back(vt[k] > 0.0 ? std::optional<double>(vm[k] / vt[k])
                                                 : std::nullopt);
    }
    const double v_abrasive = v_total - v_media;
    if (!(v_media > 0.0) || !(v_abrasive > 0.0)) {
        return res; // one species only: SI undefined
    }
    const double phi_bar = v_media / v_total;
    res.media_outside = dm / v_media >= da / v_abrasive;

    std::vector<std::vector<std::size_t>> columns;
    if (m_options.method == AcnnMethod::r2) {
        columns.resize(static_cast<std::size_t>(m_grid.n_i() * m_grid.n_j()));
        for (std::size_t q = 0; q < at.size(); ++q) {
            columns[static_cast<std::size_t>(at[q].column)].push_back(q);
        }
        for (auto& col : columns) {
            std::sort(col.begin(), col.end(), [&](std::size_t a, std::size_t b) {
                return at[a].z < at[b].z || (at[a].z == at[b].z && a < b);
            });
        }
        std::erase_if(columns, [](const auto& col) { return col.size() < 2; });
    }

    std::vector<std::size_t> perm(at.size());
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    res.l_now = measure(at, bodies, perm, phi_bar, columns);

    // Sorted relabelling: the outer species takes the positions farthest from z_c.
    std::vector<std::size_t> positions(at.size());
    std::iota(positions.begin(), positions.end(), std::size_t{0});
    std::stable_sort(positions.begin(), positions.end(), [&](std::size_t a, std::size_t b) {
        return std::abs(at[a].z - zc) > std::abs(at[b].z - zc);
    });
    std::vector<std::size_t> order(at.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_partition(order.begin(), order.end(),
                          [&](std::size_t b) { return bodies[b].media == res.media_outside; });
    for (std::size_t r = 0; r < at.size(); ++r) {
        perm[positions[r]] = order[r];
    }
    res.l_seg = measure(at, bodies, perm, phi_bar, columns);

    if (!m_options.mix_zero) {
        std::mt19937_64 rng(m_options.seed);
        double sum = 0.0;
        for (int rep = 0; rep < m_options.repeats; ++rep) {
            std::iota(perm.begin(), perm.end(), std::size_t{0});
            for (std::size_t i = perm.size(); i > 1; --i) { // Fisher–Yates, portable
                std::swap(perm[i - 1], perm[static_cast<std::size_t>(rng() % i)]);
            }
            sum += measure(at, bodies, perm, phi_bar, columns);
        }
        res.l_mix = sum / m_options.repeats;
    }
    const double span = res.l_seg - res.l_mix;
    if (span > 0.0) {
        res.si_unclipped = (res.l_now - res.l_mix) / span;
        res.si = std::clamp(*res.si_unclipped, 0.0, 1.0);
    }
    return res;
}

nlohmann::json to_json(const AcnnResult& r) {
    nlohmann::json profile = nlohmann::json::array();
    for (const auto& f : r.media_fraction) {
        profile.push_back(f ? nlohmann::json(*f) : nlohmann::json(nullptr));
    }
    return {{"time", r.time},
            {"si", r.si ? nlohmann::json(*r.si) : nlohmann::json(nullptr)},
            {"l_now", r.l_now},
            {"l_seg", r.l_seg},
            {"l_mix", r.l_mix},
            {"outer_species", r.media_outside ? "media" : "abrasive"},
            {"slab_centre", r.slab_centre},
            {"media_fraction", profile},
            {"particles", r.particles},
            {"outside", r.outside}};
}

} // namespace drumbeat::analyzer
