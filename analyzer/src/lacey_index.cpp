#include "drumbeat/analyzer/lacey_index.hpp"

#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>

namespace drumbeat::analyzer {

LaceyIndex::LaceyIndex(const schema::RunMeta& meta, LaceyOptions options)
    : m_options(options), m_particles(meta),
      m_grid(options.grid, meta.drum_diameter, meta.drum_length) {
    if (options.n_min < 1) {
        throw ConfigError("--n-min", "Lacey needs n_min >= 1 particles per kept cell");
    }
    double vm = 0.0;
    double va = 0.0;
    std::size_t nm = 0;
    std::size_t na = 0;
    for (std::size_t p = 0; p < m_particles.size(); ++p) {
        if (m_particles.role(p) == ParticleRole::media) {
            vm += m_particles.volume(p);
            ++nm;
        } else if (m_particles.role(p) == ParticleRole::abrasive) {
            va += m_particles.volume(p);
            ++na;
        }
    }
    m_w_media = nm > 0 ? vm / static_cast<double>(nm) : 0.0;
    m_w_abrasive = na > 0 ? va / static_cast<double>(na) : 0.0;
}

LaceySection LaceyIndex::section(const std::vector<const CellSums*>& cells) const {
    LaceySection s;
    double vm = 0.0;
    double vt = 0.0;
    std::size_t n_all = 0;
    for (const CellSums* c : cells) {
        vm += c->v_media;
        vt += c->v_total;
        n_all += c->n;
        s.cells_occupied += c->n > 0 ? 1 : 0;
    }
    if (!(vt > 0.0)) {
        return s;
    }
    s.p = vm / vt;
    const double q = 1.0 - s.p;
    double sw = 0.0;
    double swx = 0.0;
    double sum_v = 0.0;
    std::size_t n_kept = 0;
    for (const CellSums* c : cells) {
        if (c->n < m_options.n_min || !(c->v_total > 0.0)) {
            continue;
        }
        const double x = c->v_media / c->v_total;
        const double w = m_options.weight_by_count ? static_cast<double>(c->n) : 1.0;
        sw += w;
        swx += w * (x - s.p) * (x - s.p);
        sum_v += c->v_total;
        n_kept += c->n;
        ++s.cells_kept;
    }
    s.kept_particle_fraction = n_all > 0 ? static_cast<double>(n_kept) / n_all : 0.0;
    if (s.cells_kept == 0) {
        return s;
    }
    s.s2 = swx / sw;
    s.sigma0_2 = s.p * q;
    const double w_sample = sum_v / static_cast<double>(s.cells_kept);
    s.sigmar_2 = s.p * q * (s.p * m_w_abrasive + q * m_w_media) / w_sample;
    if (s.sigma0_2 > s.sigmar_2 && s.p > 0.0 && q > 0.0) {
        s.index = (s.sigma0_2 - s.s2) / (s.sigma0_2 - s.sigmar_2);
    }
    return s;
}

LaceyResult LaceyIndex::evaluate(const schema::Frame& frame) const {
    frame.validate(m_particles.size());
    std::vector<CellSums> sums(static_cast<std::size_t>(m_grid.cell_count()));
    for (std::size_t p = 0; p < m_particles.size(); ++p) {
        if (!m_particles.counted(p)) {
            continue;
        }
        const float* x = &frame.position[3 * p];
        const std::int32_t c = m_grid.cell_of(x[0], x[1], x[2]);
        if (c < 0) {
            continue;
        }
        CellSums& cs = sums[static_cast<std::size_t>(c)];
        cs.v_total += m_particles.volume(p);
        cs.v_media += m_particles.is_media(p) ? m_particles.volume(p) : 0.0;
        ++cs.n;
    }
    LaceyResult r;
    r.time = frame.time;
    std::vector<const CellSums*> all;
    all.reserve(sums.size());
    for (const auto& cs : sums) {
        all.push_back(&cs);
    }
    r.drum = section(all);
    for (int k = 0; k < m_grid.n_z(); ++k) {
        std::vector<const CellSums*> layer;
        for (int i = 0; i < m_grid.n_i(); ++i) {
            for (int j = 0; j < m_grid.n_j(); ++j) {
                layer.push_back(&sums[static_cast<std::size_t>(m_grid.index(i, j, k))]);
            }
        }
        r.sections.push_back(section(layer));
    }
    return r;
}

namespace {

nlohmann::json section_json(const LaceySection& s) {
    return {{"index", s.index ? nlohmann::json(*s.index) : nlohmann::json(nullptr)},
            {"p", s.p},
            {"s2", s.s2},
            {"sigma0_2", s.sigma0_2},
            {"sigmar_2", s.sigmar_2},
            {"cells_kept", s.cells_kept},
            {"cells_occupied", s.cells_occupied},
            {"kept_particle_fraction", s.kept_particle_fraction}};
}

} // namespace

nlohmann::json to_json(const LaceyResult& r) {
    nlohmann::json sections = nlohmann::json::array();
    for (const auto& s : r.sections) {
        sections.push_back(section_json(s));
    }
    return {{"time", r.time}, {"drum", section_json(r.drum)}, {"sections", sections}};
}

} // namespace drumbeat::analyzer
