#pragma once
/// @file monte_carlo_estimator.hpp
/// The paper's Monte Carlo estimate of the regional total energy (docs/PHYSICS.md §5), as an
/// option beside the exact sum.
///
/// For region c with S_c selected events in the window, energies e_1…e_S: draw K samples
/// e*_1…e*_K uniformly with replacement from the region's own events (its empirical
/// distribution, seeded mt19937_64) and estimate
///   Ê_c = S_c · (1/K) Σ_m e*_m,      SE_c = S_c · s*_c / √K
/// with s*_c the sample standard deviation of the draws (K − 1 in the denominator; SE_c = 0 for
/// K = 1 or S_c = 0). E[Ê_c] = E_c = Σ_k e_k exactly. Total: Ê = Σ_c Ê_c,
/// SE = sqrt(Σ_c SE_c²) (regions are drawn independently).
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/time_window.hpp"
#include "drumbeat/schema/event_batch.hpp"

#include <cstdint>
#include <vector>

namespace drumbeat::analyzer {

struct MonteCarloCell {
    std::uint64_t events = 0;
    double exact = 0.0;          ///< J
    double estimate = 0.0;       ///< J
    double standard_error = 0.0; ///< J
};

struct MonteCarloResult {
    std::vector<MonteCarloCell> cells; ///< flat grid order
    double exact = 0.0;
    double estimate = 0.0;
    double standard_error = 0.0;
    std::uint64_t samples_per_region = 0;
    std::uint64_t seed = 0;
};

/// The most samples per region K (`spectrum --estimator mc --samples`).
inline constexpr std::uint64_t kMaxMonteCarloSamples = 1'000'000;

class MonteCarloEstimator {
public:
    MonteCarloEstimator(Grid grid, TimeWindow window, const PairSelection& pairs);

    /// Keeps the energies of selected events of the window, per cell (memory: 4 bytes each).
    void add(const schema::EventBatch& batch);

    /// Throws ConfigError("--samples") for samples outside 1..kMaxMonteCarloSamples.
    [[nodiscard]] MonteCarloResult estimate(std::uint64_t samples, std::uint64_t seed) const;

private:
    Grid m_grid;
    TimeWindow m_window;
    std::vector<std::uint8_t> m_selected;
    std::vector<std::vector<float>> m_energy; ///< per cell
};

} // namespace drumbeat::analyzer
