#include "drumbeat/analyzer/region_accumulator.hpp"

#include "drumbeat/schema/error.hpp"
#include "worker_threads.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace drumbeat::analyzer {

RegionAccumulator::RegionAccumulator(std::vector<Grid> grids, std::vector<TimeWindow> windows,
                                     const PairSelection& pairs, ParticleGroups particles)
    : m_grids(std::move(grids)), m_windows(std::move(windows)), m_particles(std::move(particles)) {
    if (m_grids.empty()) {
        throw ConfigError("--grid", "no grid given; allowed: one or more --grid N or NxNxN'");
    }
    if (m_windows.empty()) {
        throw ConfigError("--window", "no window given; allowed: one or more --window T0:T1");
    }
    for (const auto& w : m_windows) {
        w.validate();
    }
    for (int k = 0; k < 256; ++k) {
        m_selected[static_cast<std::size_t>(k)] =
            pairs.contains(static_cast<std::uint8_t>(k)) ? 1 : 0;
    }
    m_slots.resize(m_grids.size() * m_windows.size());
    for (std::size_t g = 0; g < m_grids.size(); ++g) {
        const auto cells = static_cast<std::size_t>(m_grids[g].cell_count());
        for (std::size_t w = 0; w < m_windows.size(); ++w) {
            Slot& s = slot(g, w);
            s.energy.assign(cells + 1, 0.0);
            s.events.assign(cells + 1, 0);
            s.occupancy.assign(cells + 1, 0);
        }
    }
}

void RegionAccumulator::add(const schema::EventBatch& batch) {
    m_columns.assign(batch);
    add(m_columns);
}

void RegionAccumulator::add(const schema::EventColumnBatch& batch) {
    add(EventColumnView{batch.time.data(), batch.position.data(), batch.pair.data(),
                        batch.energy.data(), batch.size()});
}

void RegionAccumulator::add(const EventColumnView& rows) {
    const double* time = rows.time;
    const std::size_t n = rows.size;
    m_events_seen += n;
    if (n == 0) {
        return;
    }
    // Sub-range of each window (events are in time order), and the sorted set of range ends.
    m_lo.resize(m_windows.size());
    m_hi.resize(m_windows.size());
    m_cuts.clear();
    for (std::size_t w = 0; w < m_windows.size(); ++w) {
        m_lo[w] =
            static_cast<std::size_t>(std::lower_bound(time, time + n, m_windows[w].t0) - time);
        m_hi[w] = static_cast<std::size_t>(
            std::lower_bound(time + m_lo[w], time + n, m_windows[w].t1) - time);
        if (m_lo[w] < m_hi[w]) {
            m_cuts.push_back(m_lo[w]);
            m_cuts.push_back(m_hi[w]);
        }
    }
    if (m_cuts.empty()) {
        return;
    }
    std::sort(m_cuts.begin(), m_cuts.end());
    m_cuts.erase(std::unique(m_cuts.begin(), m_cuts.end()), m_cuts.end());
    select(rows);
    const std::size_t workers = std::min<std::size_t>(m_threads, m_grids.size());
    m_scratch.resize(std::max<std::size_t>(workers, 1));
    if (workers <= 1) {
        for (std::size_t g = 0; g < m_grids.size(); ++g) {
            add_grid(g, m_scratch[0]);
        }
        return;
    }
    // Grid g on worker g mod workers: each grid's sums are added by one thread, in batch order.
    run_workers(workers, [&](std::size_t t) {
        for (std::size_t g = t; g < m_grids.size(); g += workers) {
            add_grid(g, m_scratch[t]);
        }
    });
}

void RegionAccumulator::select(const EventColumnView& rows) {
    const std::size_t n = rows.size;
    m_sel_position.resize(3 * n);
    m_sel_energy.resize(n);
    m_cut_pos.resize(m_cuts.size());
    // Branch-free compaction of the selected events between consecutive cuts, once for every
    // grid: position and energy of selected event number `out`.
    const float* position = rows.position;
    const float* energy_in = rows.energy;
    const std::uint8_t* pair = rows.pair;
    float* positions = m_sel_position.data();
    float* energies = m_sel_energy.data();
    std::size_t out = 0;
    m_cut_pos[0] = 0;
    for (std::size_t s = 0; s + 1 < m_cuts.size(); ++s) {
        for (std::size_t k = m_cuts[s]; k < m_cuts[s + 1]; ++k) {
            positions[3 * out] = position[3 * k];
            positions[3 * out + 1] = position[3 * k + 1];
            positions[3 * out + 2] = position[3 * k + 2];
            energies[out] = energy_in[k];
            out += m_selected[pair[k]];
        }
        m_cut_pos[s + 1] = out;
    }
}

void RegionAccumulator::add_grid(std::size_t g, Scratch& scratch) {
    const auto compact_at = [&](std::size_t index) {
        return m_cut_pos[static_cast<std::size_t>(
            std::lower_bound(m_cuts.begin(), m_cuts.end(), index) - m_cuts.begin())];
    };
    const Grid& grid = m_grids[g];
    const std::int32_t outside = grid.cell_count();
    const std::size_t selected = m_cut_pos.back();
    scratch.cell.resize(selected);
    std::int32_t* cells = scratch.cell.data();
    const float* x = m_sel_position.data();
    // The cell of every selected event (events outside the grid go to slot `outside`).
    for (std::size_t k = 0; k < selected; ++k) {
        const std::int32_t c = grid.cell_of(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
        cells[k] = c < 0 ? outside : c;
    }
    const float* energies = m_sel_energy.data();
    for (std::size_t w = 0; w < m_windows.size(); ++w) {
        if (m_lo[w] >= m_hi[w]) {
            continue;
        }
        Slot& sl = slot(g, w);
        double* energy = sl.energy.data();
        std::uint64_t* count = sl.events.data();
        const std::size_t hi = compact_at(m_hi[w]);
        for (std::size_t k = compact_at(m_lo[w]); k < hi; ++k) {
            energy[cells[k]] += static_cast<double>(energies[k]);
            ++count[cells[k]];
        }
    }
}

void RegionAccumulator::add(const schema::Frame& frame) {
    frame.validate(m_particles.size());
    ++m_frames_seen;
    bool any = false;
    for (const auto& w : m_windows) {
        any = any || w.contains(frame.time);
    }
    if (!any) {
        return;
    }
    const std::size_t n = m_particles.size();
    m_cell.resize(n);
    for (std::size_t g = 0; g < m_grids.size(); ++g) {
        const Grid& grid = m_grids[g];
        const std::int32_t outside = grid.cell_count();
        std::size_t used = 0;
        for (std::size_t p = 0; p < n; ++p) {
            if (!m_particles.counted(p)) {
                continue;
            }
            const float* x = &frame.position[3 * p];
            const std::int32_t c = grid.cell_of(x[0], x[1], x[2]);
            m_cell[used++] = c < 0 ? outside : c;
        }
        for (std::size_t w = 0; w < m_windows.size(); ++w) {
            if (!m_windows[w].contains(frame.time)) {
                continue;
            }
            Slot& s = slot(g, w);
            ++s.frames;
            for (std::size_t q = 0; q < used; ++q) {
                ++s.occupancy[static_cast<std::size_t>(m_cell[q])];
            }
        }
    }
}

void RegionAccumulator::add_cell_sums(std::size_t grid, std::size_t window,
                                      const std::vector<double>& energy,
                                      const std::vector<std::uint64_t>& events) {
    if (grid >= m_grids.size() || window >= m_windows.size()) {
        throw InternalError(fmt::format("RegionAccumulator::add_cell_sums({}, {}) of {} grids, {} "
                                        "windows",
                                        grid, window, m_grids.size(), m_windows.size()));
    }
    Slot& s = slot(grid, window);
    if (energy.size() != s.energy.size() || events.size() != s.events.size()) {
        throw InternalError(fmt::format("RegionAccumulator::add_cell_sums: {} / {} sums for {} "
                                        "slots",
                                        energy.size(), events.size(), s.energy.size()));
    }
    for (std::size_t c = 0; c < energy.size(); ++c) {
        s.energy[c] += energy[c];
        s.events[c] += events[c];
    }
}

RegionTotals RegionAccumulator::totals(std::size_t grid, std::size_t window) const {
    if (grid >= m_grids.size() || window >= m_windows.size()) {
        throw InternalError(fmt::format("RegionAccumulator::totals({}, {}) of {} grids, {} windows",
                                        grid, window, m_grids.size(), m_windows.size()));
    }
    const Slot& s = m_slots[grid * m_windows.size() + window];
    const auto cells = static_cast<std::size_t>(m_grids[grid].cell_count());
    RegionTotals t;
    t.window = m_windows[window];
    t.energy.assign(s.energy.begin(), s.energy.begin() + static_cast<std::ptrdiff_t>(cells));
    t.events.assign(s.events.begin(), s.events.begin() + static_cast<std::ptrdiff_t>(cells));
    t.occupancy.assign(s.occupancy.begin(),
                       s.occupancy.begin() + static_cast<std::ptrdiff_t>(cells));
    t.frames = s.frames;
    for (std::size_t c = 0; c < cells; ++c) {
        t.selected_events += t.events[c];
        t.selected_energy += t.energy[c];
    }
    t.outside_events = s.events[cells];
    t.outside_energy = s.energy[cells];
    t.outside_particles = s.occupancy[cells];
    return t;
}

} // namespace drumbeat::analyzer
