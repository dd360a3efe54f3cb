// slab_boundaries against a brute-force weighted quantile: for each face r, every distinct z is
// tried and the smallest v with R · W(z ≤ v) > r · W kept, in integer arithmetic (the weights
// here are whole numbers, or multiples of 1/8, so the engine's double sums are exact too).
#include "drumbeat/sim/slab_cut.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

using drumbeat::sim::slab_boundaries;
using drumbeat::sim::slab_imbalance;
using drumbeat::sim::slab_of;

/// `weight` in units of 1/8 (integers); empty: unit weights.
std::vector<double> brute_force(const std::vector<double>& z, std::vector<std::int64_t> eighths,
                                std::size_t slabs) {
    std::vector<double> faces(slabs - 1, 0.0);
    if (z.empty()) {
        return faces;
    }
    std::int64_t total = 0;
    for (const auto w : eighths) {
        total += w;
    }
    if (eighths.empty() || total == 0) {
        eighths.assign(z.size(), 1);
        total = static_cast<std::int64_t>(z.size());
    }
    const auto big_r = static_cast<std::int64_t>(slabs);
    for (std::size_t r = 1; r < slabs; ++r) {
        double best = std::numeric_limits<double>::infinity();
        for (const double v : z) {
            std::int64_t at_or_below = 0;
            for (std::size_t i = 0; i < z.size(); ++i) {
                at_or_below += z[i] <= v ? eighths[i] : 0;
            }
            if (big_r * at_or_below > static_cast<std::int64_t>(r) * total) {
                best = std::min(best, v);
            }
        }
        faces[r - 1] = best;
    }
    return faces;
}

std::vector<double> to_weights(const std::vector<std::int64_t>& eighths) {
    std::vector<double> w;
    for (const auto e : eighths) {
        w.push_back(static_cast<double>(e) / 8.0);
    }
    return w;
}

} // namespace

TEST_CASE("Slab faces are the weighted quantiles of a brute-force search", "[unit][slab_cut]") {
    std::mt19937_64 rng(7);
    for (int trial = 0; trial < 400; ++trial) {
        const std::size_t n = rng() % 40;
        const std::size_t slabs = 1 + rng() % 6; // R > N in some trials
        const bool ties = trial % 2 == 0;        // z from a few values only
        std::vector<double> z(n);
        std::vector<std::int64_t> eighths(n);
        for (std::size_t i = 0; i < n; ++i) {
            z[i] = ties ? 0.01 * static_cast<double>(rng() % 5)
                        : std::ldexp(static_cast<double>(rng() % 1000000), -20);
            // a third zero, the rest up to 12 whole units, in eighths
            eighths[i] = rng() % 3 == 0 ? 0 : static_cast<std::int64_t>(rng() % 97);
        }
        INFO("trial " << trial << " n " << n << " slabs " << slabs);
        const auto faces = slab_boundaries(z, to_weights(eighths), slabs);
        REQUIRE(faces == brute_force(z, eighths, slabs));
        // what each slab then holds: at most its share below each face, past it with the face
        std::vector<std::int64_t> held(slabs, 0);
        std::int64_t total = 0;
        for (std::size_t i = 0; i < n; ++i) {
            held[slab_of(faces, z[i])] += eighths[i];
            total += eighths[i];
        }
        std::int64_t below = 0;
        for (std::size_t r = 1; r < slabs && total > 0; ++r) {
            below += held[r - 1];
            CHECK(static_cast<std::int64_t>(slabs) * below <= static_cast<std::int64_t>(r) * total);
        }
    }
}

TEST_CASE("Unit weights give the particle-count quantiles", "[unit][slab_cut]") {
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 200; ++trial) {
        const std::size_t n = 1 + rng() % 50;
        const std::size_t slabs = 1 + rng() % 7;
        std::vector<double> z(n);
        for (auto& v : z) {
            v = std::uniform_real_distribution<double>(0.0, 0.4)(rng);
        }
        // the count cut: the element of rank min(n − 1, ⌊r n / R⌋) (std::nth_element)
        std::vector<double> expected(slabs - 1);
        for (std::size_t r = 1; r < slabs; ++r) {
            std::vector<double> copy = z;
            const std::size_t at = std::min(n - 1, r * n / slabs);
            std::nth_element(copy.begin(), copy.begin() + static_cast<std::ptrdiff_t>(at),
                             copy.end());
            expected[r - 1] = copy[at];
        }
        REQUIRE(slab_boundaries(z, {}, slabs) == expected);
        REQUIRE(slab_boundaries(z, std::vector<double>(n, 1.0), slabs) == expected);
        REQUIRE(slab_boundaries(z, std::vector<double>(n, 0.0), slabs) == expected);
        REQUIRE(slab_boundaries(z, std::vector<double>(n, 2.5), slabs) == expected);
    }
}

TEST_CASE("A heavy half moves the faces into it", "[unit][slab_cut]") {
    // 100 particles evenly in z ∈ [0, 1): those below 0.5 weigh 3, the others 1. Of W = 200,
    // the lower half holds 150: two slabs meet where 100 is reached, at z = 100/3 · 0.01 → the
    // particle at 0.33 (W(z < 0.33) = 99 ≤ 100 < 102).
    std::vector<double> z, w;
    for (int i = 0; i < 100; ++i) {
        z.push_back(0.01 * i);
        w.push_back(i < 50 ? 3.0 : 1.0);
    }
    const auto faces = slab_boundaries(z, w, 2);
    REQUIRE(faces.size() == 1);
    CHECK(faces[0] == z[33]);
    CHECK(slab_of(faces, z[32]) == 0);
    CHECK(slab_of(faces, z[33]) == 1);
    // more slabs than particles: empty slabs, every particle in one
    const auto many = slab_boundaries(std::vector<double>{0.2, 0.1}, {}, 5);
    CHECK(many == std::vector<double>{0.1, 0.1, 0.2, 0.2});
    CHECK(slab_boundaries({}, {}, 3) == std::vector<double>{0.0, 0.0});
    CHECK(slab_boundaries(z, w, 1).empty());
}

TEST_CASE("Equal inputs give equal faces and the input order of equal z does not matter",
          "[unit][slab_cut]") {
    std::vector<double> z{0.3, 0.1, 0.1, 0.2, 0.1, 0.3};
    std::vector<double> w{1, 5, 0, 2, 1, 4};
    const auto a = slab_boundaries(z, w, 3);
    std::vector<double> zr(z.rbegin(), z.rend()), wr(w.rbegin(), w.rend());
    CHECK(slab_boundaries(zr, wr, 3) == a);
    // W = 13, T = 13/3, 26/3: W(z ≤ 0.1) = 6 > 13/3 → 0.1; W(z ≤ 0.2) = 8 ≤ 26/3 → 0.3
    CHECK(a == std::vector<double>{0.1, 0.3});
}

TEST_CASE("Bad slab-cut input is refused", "[unit][slab_cut]") {
    const std::vector<double> z{0.1, 0.2};
    CHECK_THROWS_AS(slab_boundaries(z, {}, 0), std::invalid_argument);
    CHECK_THROWS_AS(slab_boundaries(z, std::vector<double>{1.0}, 2), std::invalid_argument);
    CHECK_THROWS_AS(slab_boundaries(z, std::vector<double>{1.0, -1.0}, 2), std::invalid_argument);
    CHECK_THROWS_AS(slab_boundaries(z, std::vector<double>{1.0, std::nan("")}, 2),
                    std::invalid_argument);
    CHECK_THROWS_AS(slab_boundaries(std::vector<double>{0.1, HUGE_VAL}, {}, 2),
                    std::invalid_argument);
}

TEST_CASE("slab_imbalance is the largest slab's weight over the mean", "[unit][slab_cut]") {
    // z = 0 … 9, one face at 2.5: slabs of 3 and 7 particles, mean 5 → 7/5
    std::vector<double> z(10);
    for (std::size_t i = 0; i < z.size(); ++i) {
        z[i] = static_cast<double>(i);
    }
    CHECK(slab_imbalance(z, {}, std::vector<double>{2.5}) == Approx(1.4).epsilon(1e-15));
    // a particle on a face lies above it (slab_of): face 3 → 3 and 7 again
    CHECK(slab_imbalance(z, {}, std::vector<double>{3.0}) == Approx(1.4).epsilon(1e-15));
    // weights: the four lowest weigh 4 each (16), the six others 1 (6); face 3.5 → 16 / 11
    std::vector<double> w{4, 4, 4, 4, 1, 1, 1, 1, 1, 1};
    CHECK(slab_imbalance(z, w, std::vector<double>{3.5}) == Approx(16.0 / 11.0).epsilon(1e-15));
    // four slabs of 2, 3, 3, 2 particles: the largest 3 over the mean 2.5
    CHECK(slab_imbalance(z, {}, std::vector<double>{1.5, 4.5, 7.5}) == Approx(1.2).epsilon(1e-15));
    // an even cut: 1
    CHECK(slab_imbalance(z, {}, std::vector<double>{4.5}) == 1.0);
    // the faces slab_boundaries cuts for these weights (W = 22, target 11: W(z ≤ 1) = 8,
    // W(z ≤ 2) = 12 > 11 → face 2): slabs of 8 and 14 → 14 / 11
    const auto faces = slab_boundaries(z, w, 2);
    REQUIRE(faces == std::vector<double>{2.0});
    CHECK(slab_imbalance(z, w, faces) == Approx(14.0 / 11.0).epsilon(1e-15));
    // no weight at all, no particle, no face
    CHECK(slab_imbalance(z, std::vector<double>(10, 0.0), std::vector<double>{4.5}) == 1.0);
    CHECK(slab_imbalance({}, {}, std::vector<double>{0.0}) == 1.0);
    CHECK(slab_imbalance(z, {}, {}) == 1.0);
    CHECK_THROWS_AS(slab_imbalance(z, std::vector<double>{1.0}, {}), std::invalid_argument);
}
