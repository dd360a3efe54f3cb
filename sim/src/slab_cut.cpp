#include "drumbeat/sim/slab_cut.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace drumbeat::sim {

std::vector<double> slab_boundaries(std::span<const double> z, std::span<const double> weight,
                                    std::size_t slabs) {
    if (slabs == 0) {
        throw std::invalid_argument("slab_boundaries: no slab asked for; allowed: slabs >= 1");
    }
    const std::size_t n = z.size();
    if (!weight.empty() && weight.size() != n) {
        throw std::invalid_argument("slab_boundaries: " + std::to_string(weight.size()) +
                                    " weights for " + std::to_string(n) +
                                    " particles; allowed: one a particle, or none");
    }
    std::vector<double> faces(slabs - 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(z[i])) {
            throw std::invalid_argument("slab_boundaries: z of particle " + std::to_string(i) +
                                        " is not finite; allowed: finite");
        }
        if (!weight.empty() && !(std::isfinite(weight[i]) && weight[i] >= 0.0)) {
            throw std::invalid_argument("slab_boundaries: weight of particle " + std::to_string(i) +
                                        " is " + std::to_string(weight[i]) +
                                        "; allowed: finite and >= 0");
        }
    }
    if (n == 0 || slabs == 1) {
        return faces;
    }
    if (weight.empty()) { // unit weights: face r is the z at sorted position ⌊r n / R⌋ (< n)
        std::vector<double> sorted(z.begin(), z.end());
        for (std::size_t r = 1; r < slabs; ++r) {
            const std::size_t at = std::min(n - 1, r * n / slabs);
            std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(at),
                             sorted.end());
            faces[r - 1] = sorted[at];
        }
        std::sort(faces.begin(), faces.end());
        return faces;
    }
    std::vector<std::pair<double, std::uint32_t>> order(n);
    for (std::size_t i = 0; i < n; ++i) {
        order[i] = {z[i], static_cast<std::uint32_t>(i)};
    }
    std::sort(order.begin(), order.end()); // by z, then index: a strict total order
    // prefix[k]: the weight of the k particles before position k, in the sorted order.
    std::vector<double> prefix(n + 1, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
        prefix[k + 1] = prefix[k] + weight[order[k].second];
    }
    if (!(prefix[n] > 0.0)) { // no weight at all: the count cut
        for (std::size_t k = 0; k < n; ++k) {
            prefix[k + 1] = static_cast<double>(k + 1);
        }
    }
    const double total = prefix[n];
    const auto r_slabs = static_cast<double>(slabs);
    for (std::size_t r = 1; r < slabs; ++r) {
        const double target = static_cast<double>(r) * total;
        // The first position in [1, n) with R · S_k > r · W; the face is the one before it.
        const auto past = std::partition_point(prefix.begin() + 1, prefix.begin() + n,
                                               [&](double s) { return r_slabs * s <= target; });
        const auto k = static_cast<std::size_t>(past - prefix.begin()) - 1;
        faces[r - 1] = order[k].first;
    }
    return faces;
}

double slab_imbalance(std::span<const double> z, std::span<const double> weight,
                      std::span<const double> boundaries) {
    if (!weight.empty() && weight.size() != z.size()) {
        throw std::invalid_argument("slab_imbalance: " + std::to_string(weight.size()) +
                                    " weights for " + std::to_string(z.size()) +
                                    " particles; allowed: one a particle, or none");
    }
    std::vector<double> sums(boundaries.size() + 1, 0.0);
    double total = 0.0;
    for (std::size_t i = 0; i < z.size(); ++i) {
        const double w = weight.empty() ? 1.0 : weight[i];
        sums[slab_of(boundaries, z[i])] += w;
        total += w;
    }
    if (!(total > 0.0)) {
        return 1.0;
    }
    const double largest = *std::max_element(sums.begin(), sums.end());
    return largest * static_cast<double>(sums.size()) / total;
}

std::size_t slab_of(std::span<const double> boundaries, double z) noexcept {
    return static_cast<std::size_t>(std::upper_bound(boundaries.begin(), boundaries.end(), z) -
                                    boundaries.begin());
}

} // namespace drumbeat::sim
