#pragma once
/// @file energy_spectrum.hpp
/// Histograms of event energies (J) with logarithmic bins chosen at analysis time, one per
/// selected pair type, optionally restricted to a time window and to a set of grid cells.
///
/// Bins: edges E_b = E_min · (E_max/E_min)^(b/B), b = 0…B; bin b holds E_b <= e < E_b+1.
/// e < E_min (including e <= 0) is underflow, e >= E_max overflow. Each bin carries the count
/// and the summed energy (double) of its events.
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/time_window.hpp"
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/pair_table.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::analyzer {

class LogBins {
public:
    /// Throws ConfigError("--bins") unless 0 < e_min < e_max (finite) and 1 <= bins <= 10^6.
    LogBins(double e_min, double e_max, int bins);
    [[nodiscard]] int bins() const noexcept { return m_bins; }
    [[nodiscard]] double edge(int b) const noexcept;
    /// −1 for underflow, bins() for overflow, else the bin of e.
    [[nodiscard]] int bin_of(double e) const noexcept;

private:
    double m_min;
    double m_max;
    int m_bins;
    double m_scale; ///< B / ln(E_max/E_min)
};

/// Restriction of a spectrum to some cells of one grid (a "region").
struct RegionFilter {
    Grid grid;
    std::vector<std::int32_t> cells; ///< flat cell indices of the grid
};

struct SpectrumHistogram {
    std::string pair;
    std::vector<std::uint64_t> counts;
    std::vector<double> energy; ///< J per bin
    std::uint64_t underflow = 0;
    std::uint64_t overflow = 0;
    double underflow_energy = 0.0;
    double overflow_energy = 0.0;
    [[nodiscard]] std::uint64_t total_count() const noexcept;
    [[nodiscard]] double total_energy() const noexcept;
};

class EnergySpectrum {
public:
    EnergySpectrum(const schema::PairTable& table, const PairSelection& pairs, LogBins bins,
                   std::optional<TimeWindow> window = std::nullopt,
                   std::optional<RegionFilter> region = std::nullopt);

    void add(const schema::EventBatch& batch);

    [[nodiscard]] const LogBins& bins() const noexcept { return m_bins; }
    /// One histogram per selected pair, in pair-table order.
    [[nodiscard]] const std::vector<SpectrumHistogram>& histograms() const noexcept {
        return m_hist;
    }

private:
    LogBins m_bins;
    std::optional<TimeWindow> m_window;
    std::optional<RegionFilter> m_region;
    std::vector<std::uint8_t> m_in_region; ///< per cell of the region's grid
    std::vector<int> m_slot;               ///< pair index -> histogram, −1 unselected
    std::vector<SpectrumHistogram> m_hist;
};

[[nodiscard]] nlohmann::json to_json(const EnergySpectrum& spectrum);

} // namespace drumbeat::analyzer
