// Energy spectra (log bins chosen by the test) and the Monte Carlo estimator of the regional
// total energy (mean within 3 standard errors of the exact sum).
#include "drumbeat/analyzer/energy_spectrum.hpp"
#include "drumbeat/analyzer/monte_carlo_estimator.hpp"
#include "drumbeat/schema/error.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

using namespace drumbeat;
using namespace drumbeat::analyzer;

namespace {

schema::CollisionEvent event(double t, double x, double y, double z, float e, std::uint8_t pair) {
    schema::CollisionEvent ev{};
    ev.time = t;
    ev.position[0] = static_cast<float>(x);
    ev.position[1] = static_cast<float>(y);
    ev.position[2] = static_cast<float>(z);
    ev.energy_rolling = e;
    ev.pair = pair;
    return ev;
}

const schema::PairTable& table() {
    static const schema::PairTable t({"abrasive", "media"}); // 1 abrasive-media, 2 media-media
    return t;
}

} // namespace

TEST_CASE("LogBins: decade bins, min included, max overflow, non-positive underflow", "[unit]") {
    const LogBins bins(std::ldexp(1.0, -10), 1.0, 10); // edges 2^-10 … 2^0, exact in float
    CHECK(bins.bin_of(std::ldexp(1.0, -10)) == 0);
    CHECK(bins.bin_of(std::ldexp(1.0, -11)) == -1);
    CHECK(bins.bin_of(0.0) == -1);
    CHECK(bins.bin_of(-1.0) == -1);
    CHECK(bins.bin_of(1.0) == 10);
    for (int b = 0; b < 10; ++b) {
        // 1.5 · 2^(b − 10) lies inside bin b.
        CHECK(bins.bin_of(1.5 * std::ldexp(1.0, b - 10)) == b);
        CHECK(bins.edge(b) == Approx(std::ldexp(1.0, b - 10)).epsilon(1e-12));
    }
    CHECK_THROWS_AS(LogBins(0.0, 1.0, 10), ConfigError);
    CHECK_THROWS_AS(LogBins(1.0, 1.0, 10), ConfigError);
    CHECK_THROWS_AS(LogBins(1e-3, 1.0, 0), ConfigError);
}

TEST_CASE("EnergySpectrum per pair type, window and region", "[unit]") {
    const PairSelection pairs(table(), "abrasive-media,media-media");
    schema::EventBatch batch;
    // Decades: bins [1e-6,1e-5) … [0.1,1); values 3·10^(b−6) land in bin b.
    for (int b = 0; b < 6; ++b) {
        for (int m = 0; m <= b; ++m) { // b + 1 events in bin b, abrasive-media
            batch.events.push_back(event(0.1 * b, -0.2, -0.2, 0.1,
                                         static_cast<float>(3.0 * std::pow(10.0, b - 6)), 1));
        }
    }
    batch.events.push_back(event(0.7, 0.2, 0.2, 0.4, 3e-3f, 2)); // media-media, bin 3
    batch.events.push_back(event(0.8, 0.2, 0.2, 0.4, 5e-7f, 2)); // underflow
    batch.events.push_back(event(0.9, 0.2, 0.2, 0.4, 2.0f, 2));  // overflow
    batch.events.push_back(event(0.9, 0.2, 0.2, 0.4, 3e-3f, 0)); // unselected pair
    const LogBins bins(1e-6, 1.0, 6);

    EnergySpectrum all(table(), pairs, bins);
    all.add(batch);
    REQUIRE(all.histograms().size() == 2);
    const auto& am = all.histograms()[0];
    CHECK(am.pair == "abrasive-media");
    CHECK(am.counts == std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6});
    CHECK(am.energy[5] == Approx(6 * 0.3).epsilon(1e-6));
    const auto& mm = all.histograms()[1];
    CHECK(mm.pair == "media-media");
    CHECK(mm.counts == std::vector<std::uint64_t>{0, 0, 0, 1, 0, 0});
    CHECK(mm.underflow == 1);
    CHECK(mm.overflow == 1);
    CHECK(mm.total_count() == 3);
    CHECK(mm.total_energy() == Approx(3e-3 + 5e-7 + 2.0).epsilon(1e-6));

    EnergySpectrum windowed(table(), pairs, bins, TimeWindow{0.1, 0.3});
    windowed.add(batch);
    CHECK(windowed.histograms()[0].counts == std::vector<std::uint64_t>{0, 2, 3, 0, 0, 0});
    CHECK(windowed.histograms()[1].total_count() == 0);

    // Region: the cell of (0.2, 0.2, 0.4) in a 2x2x2 grid of D = 1, L = 1 is (1, 1, 0).
    const Grid grid(GridSpec{GridKind::cartesian, 2, 2, 0, 0.0}, 1.0, 1.0);
    EnergySpectrum region(table(), pairs, bins, std::nullopt,
                          RegionFilter{grid, {grid.index(1, 1, 0)}});
    region.add(batch);
    CHECK(region.histograms()[0].total_count() == 0);
    CHECK(region.histograms()[1].total_count() == 3);
    const auto j = to_json(region);
    CHECK(j.at("edges").size() == 7);
    CHECK(j.at("histograms")[1].at("overflow").at("count") == 1);
}

TEST_CASE("Monte Carlo estimator: mean within 3 standard errors of the exact sum", "[unit]") {
    const PairSelection pairs(table(), "abrasive-media");
    const Grid grid(GridSpec{GridKind::cartesian, 5, 5, 0, 0.0}, 1.0, 1.0);
    MonteCarloEstimator mc(grid, {0.0, 1.0}, pairs);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::lognormal_distribution<double> logn(-9.0, 1.5);
    schema::EventBatch batch;
    double exact = 0.0;
    for (int k = 0; k < 20000; ++k) {
        const auto e = static_cast<float>(logn(rng));
        const double t = k * 5e-5; // 0 … 1 s: all in the window
        batch.events.push_back(event(t, u(rng) - 0.5, u(rng) - 0.5, u(rng), e, 1));
        exact += e;
        batch.events.push_back(event(t, 0.0, 0.0, 0.5, 1.0f, 2)); // other pair: ignored
    }
    mc.add(batch);
    const MonteCarloResult one = mc.estimate(200, 1);
    CHECK(one.exact == Approx(exact).epsilon(1e-9));
    CHECK(one.standard_error > 0.0);
    CHECK(std::abs(one.estimate - exact) < 3.0 * one.standard_error);
    // Over 100 seeds: at least 95 % within 3 SE, and the mean of the estimates within
    // 3 SE / sqrt(100) of the exact sum (the estimator is unbiased).
    int within = 0;
    double mean = 0.0;
    double se = 0.0;
    for (std::uint64_t seed = 1; seed <= 100; ++seed) {
        const MonteCarloResult r = mc.estimate(200, seed);
        within += std::abs(r.estimate - exact) < 3.0 * r.standard_error ? 1 : 0;
        mean += r.estimate / 100.0;
        se += r.standard_error / 100.0;
    }
    CHECK(within >= 95);
    CHECK(std::abs(mean - exact) < 3.0 * se / 10.0);
    // More samples, smaller error; the same seed repeats the same estimate.
    CHECK(mc.estimate(3200, 9).standard_error < mc.estimate(50, 9).standard_error);
    CHECK(mc.estimate(50, 9).estimate == mc.estimate(50, 9).estimate);
    CHECK_THROWS_AS(mc.estimate(0, 1), ConfigError);
}
