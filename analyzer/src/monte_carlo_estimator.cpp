#include "drumbeat/analyzer/monte_carlo_estimator.hpp"

#include "drumbeat/schema/error.hpp"

#include <cmath>
#include <fmt/format.h>
#include <random>

namespace drumbeat::analyzer {

MonteCarloEstimator::MonteCarloEstimator(Grid grid, TimeWindow window, const PairSelection& pairs)
    : m_grid(std::move(grid)), m_window(window), m_selected(256, 0),
      m_energy(static_cast<std::size_t>(m_grid.cell_count())) {
    m_window.validate();
    for (int k = 0; k < 256; ++k) {
        m_selected[static_cast<std::size_t>(k)] =
            pairs.contains(static_cast<std::uint8_t>(k)) ? 1 : 0;
    }
}

void MonteCarloEstimator::add(const schema::EventBatch& batch) {
    for (const auto& ev : batch.events) {
        if (m_selected[ev.pair] == 0 || !m_window.contains(ev.time)) {
            continue;
        }
        const std::int32_t c = m_grid.cell_of(ev.position[0], ev.position[1], ev.position[2]);
        if (c >= 0) {
            m_energy[static_cast<std::size_t>(c)].push_back(ev.energy());
        }
    }
}

MonteCarloResult MonteCarloEstimator::estimate(std::uint64_t samples, std::uint64_t seed) const {
    if (samples < 1 || samples > kMaxMonteCarloSamples) {
        throw ConfigError("--samples", fmt::format("{} samples per region; allowed: 1..{}", samples,
                                                   kMaxMonteCarloSamples));
    }
    MonteCarloResult r;
    r.samples_per_region = samples;
    r.seed = seed;
    r.cells.resize(m_energy.size());
    std::mt19937_64 rng(seed);
    double var_total = 0.0;
    for (std::size_t c = 0; c < m_energy.size(); ++c) {
        const auto& e = m_energy[c];
        MonteCarloCell& cell = r.cells[c];
        cell.events = e.size();
        for (const float v : e) {
            cell.exact += v;
        }
        if (!e.empty()) {
            // Welford mean and variance of the K draws.
            double mean = 0.0;
            double m2 = 0.0;
            for (std::uint64_t m = 0; m < samples; ++m) {
                const double x = e[static_cast<std::size_t>(rng() % e.size())];
                const double delta = x - mean;
                mean += delta / static_cast<double>(m + 1);
                m2 += delta * (x - mean);
            }
            const auto s = static_cast<double>(e.size());
            cell.estimate = s * mean;
            if (samples > 1) {
                const double var = m2 / static_cast<double>(samples - 1);
                cell.standard_error = s * std::sqrt(var / static_cast<double>(samples));
            }
        }
        r.exact += cell.exact;
        r.estimate += cell.estimate;
        var_total += cell.standard_error * cell.standard_error;
    }
    r.standard_error = std::sqrt(var_total);
    return r;
}

} // namespace drumbeat::analyzer
