#include "drumbeat/analyzer/energy_spectrum.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace drumbeat::analyzer {

LogBins::LogBins(double e_min, double e_max, int bins) : m_min(e_min), m_max(e_max), m_bins(bins) {
    if (!(e_min > 0.0) || !(e_max > e_min) || !std::isfinite(e_max) || bins < 1 ||
        bins > 1'000'000) {
        const bool bins_bad = bins < 1 || bins > 1'000'000;
        const char* key = bins_bad ? "--bins" : !(e_min > 0.0) ? "--emin" : "--emax";
        throw ConfigError(key, fmt::format("log bins need 0 < min < max and 1 <= bins <= "
                                           "1000000 (got min {} J, max {} J, {} bins)",
                                           e_min, e_max, bins));
    }
    m_scale = bins / std::log(e_max / e_min);
}

double LogBins::edge(int b) const noexcept {
    if (b <= 0) {
        return m_min;
    }
    if (b >= m_bins) {
        return m_max;
    }
    return m_min * std::exp(b / m_scale);
}

int LogBins::bin_of(double e) const noexcept {
    if (!(e >= m_min)) {
        return -1;
    }
    if (e >= m_max) {
        return m_bins;
    }
    int b = static_cast<int>(std::log(e / m_min) * m_scale);
    b = std::clamp(b, 0, m_bins - 1);
    // Correct rounding so that edge(b) <= e < edge(b + 1) holds exactly.
    if (e < edge(b) && b > 0) {
        --b;
    } else if (b + 1 < m_bins && e >= edge(b + 1)) {
        ++b;
    }
    return b;
}

std::uint64_t SpectrumHistogram::total_count() const noexcept {
    std::uint64_t n = underflow + overflow;
    for (const auto c : counts) {
        n += c;
    }
    return n;
}

double SpectrumHistogram::total_energy() const noexcept {
    double e = underflow_energy + overflow_energy;
    for (const auto v : energy) {
        e += v;
    }
    return e;
}

EnergySpectrum::EnergySpectrum(const schema::PairTable& table, const PairSelection& pairs,
                               LogBins bins, std::optional<TimeWindow> window,
                               std::optional<RegionFilter> region)
    : m_bins(bins), m_window(window), m_region(std::move(region)), m_slot(256, -1) {
    if (m_window) {
        m_window->validate();
    }
    if (m_region) {
        m_in_region.assign(static_cast<std::size_t>(m_region->grid.cell_count()), 0);
        for (const auto c : m_region->cells) {
            if (c < 0 || c >= m_region->grid.cell_count()) {
                throw ConfigError("--region", fmt::format("cell {} is not in grid {} ({} cells)", c,
                                                          m_region->grid.spec().label(),
                                                          m_region->grid.cell_count()));
            }
            m_in_region[static_cast<std::size_t>(c)] = 1;
        }
    }
    for (std::size_t k = 0; k < table.size(); ++k) {
        if (pairs.contains(static_cast<std::uint8_t>(k))) {
            m_slot[k] = static_cast<int>(m_hist.size());
            SpectrumHistogram h;
            h.pair = table[k].name;
            h.counts.assign(static_cast<std::size_t>(bins.bins()), 0);
            h.energy.assign(static_cast<std::size_t>(bins.bins()), 0.0);
            m_hist.push_back(std::move(h));
        }
    }
}

void EnergySpectrum::add(const schema::EventBatch& batch) {
    for (const auto& ev : batch.events) {
        const int s = m_slot[ev.pair];
        if (s < 0 || (m_window && !m_window->contains(ev.time))) {
            continue;
        }
        if (m_region) {
            const std::int32_t c =
                m_region->grid.cell_of(ev.position[0], ev.position[1], ev.position[2]);
            if (c < 0 || m_in_region[static_cast<std::size_t>(c)] == 0) {
                continue;
            }
        }
        const double e = ev.energy();
        SpectrumHistogram& h = m_hist[static_cast<std::size_t>(s)];
        const int b = m_bins.bin_of(e);
        if (b < 0) {
            ++h.underflow;
            h.underflow_energy += e;
        } else if (b >= m_bins.bins()) {
            ++h.overflow;
            h.overflow_energy += e;
        } else {
            ++h.counts[static_cast<std::size_t>(b)];
            h.energy[static_cast<std::size_t>(b)] += e;
        }
    }
}

nlohmann::json to_json(const EnergySpectrum& spectrum) {
    std::vector<double> edges;
    for (int b = 0; b <= spectrum.bins().bins(); ++b) {
        edges.push_back(spectrum.bins().edge(b));
    }
    nlohmann::json hist = nlohmann::json::array();
    for (const auto& h : spectrum.histograms()) {
        hist.push_back({{"pair", h.pair},
                        {"counts", h.counts},
                        {"energy", h.energy},
                        {"underflow", {{"count", h.underflow}, {"energy", h.underflow_energy}}},
                        {"overflow", {{"count", h.overflow}, {"energy", h.overflow_energy}}}});
    }
    return {{"edges", edges}, {"histograms", hist}};
}

} // namespace drumbeat::analyzer
